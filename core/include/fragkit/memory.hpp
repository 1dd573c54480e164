// What the machine can still hold, so that a reader refuses a file that declares more than
// that before allocating (a bare std::bad_alloc, or the OOM killer, otherwise).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace fragkit {

/// Bytes this process can still allocate: MemAvailable of /proc/meminfo, lowered to the
/// cgroup's memory limit minus its usage when one is set (containers) [B]. 0 when unknown.
std::uint64_t available_memory_bytes();

/// "800 GB", "3.2 MB": a byte count for a message.
std::string format_bytes(double bytes);

/// Refuses, before allocating, a read of `bytes` that would take more than half of the
/// memory available (the caller needs about as much again to use the data): throws
/// fragkit::Error (input_file) "<component>: '<path>': <what> needs <size>, more than half of
/// the <available> of memory available". No check when the available memory is unknown.
void check_read_size(std::uint64_t bytes, std::string_view component,
                     const std::filesystem::path& path, std::string_view what);

/// Refuses, before allocating, work that needs about `bytes` when that is more than the memory
/// available: throws fragkit::Error (input_file) "<component>: '<path>': <what> needs about
/// <size>, more than the <available> of memory available". No check when unknown.
void check_memory_need(std::uint64_t bytes, std::string_view component,
                       const std::filesystem::path& path, std::string_view what);

}  // namespace fragkit
