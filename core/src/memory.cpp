#include "fragkit/memory.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>

#include "fragkit/error.hpp"

namespace fragkit {

namespace {

constexpr std::uint64_t kAlwaysFits = 64ull << 20;  // [B] not worth checking

// A number in a one-line file ("max" or missing: none).
std::uint64_t read_number(const char* path) {
  std::ifstream in(path);
  std::string s;
  if (!(in >> s) || s == "max") return std::numeric_limits<std::uint64_t>::max();
  try {
    return std::stoull(s);
  } catch (const std::exception&) {
    return std::numeric_limits<std::uint64_t>::max();
  }
}

}  // namespace

std::uint64_t available_memory_bytes() {
  std::uint64_t avail = 0;
  std::ifstream meminfo("/proc/meminfo");
  for (std::string line; std::getline(meminfo, line);)
    if (line.rfind("MemAvailable:", 0) == 0) {
      std::istringstream w(line.substr(13));
      std::uint64_t kb = 0;
      if (w >> kb) avail = kb * 1024;
    }
  // cgroup v2, then v1: the limit minus what the group already uses
  for (const auto& [limit_file, usage_file] :
       {std::pair{"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"},
        {"/sys/fs/cgroup/memory/memory.limit_in_bytes",
         "/sys/fs/cgroup/memory/memory.usage_in_bytes"}}) {
    const std::uint64_t limit = read_number(limit_file);
    if (limit == std::numeric_limits<std::uint64_t>::max()) continue;
    const std::uint64_t used = read_number(usage_file);
    const std::uint64_t left =
        used == std::numeric_limits<std::uint64_t>::max() || used > limit ? 0 : limit - used;
    avail = avail == 0 ? left : std::min(avail, left);
    break;
  }
  return avail;
}

std::string format_bytes(double b) {
  const char* unit[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int k = 0;
  while (b >= 1000 && k < 6) {
    b /= 1000;
    ++k;
  }
  return fmt::format("{:.3g} {}", b, unit[k]);
}

void check_read_size(std::uint64_t bytes, std::string_view component,
                     const std::filesystem::path& path, std::string_view what) {
  if (bytes <= kAlwaysFits) return;  // no /proc read for the many small datasets of a file
  const std::uint64_t avail = available_memory_bytes();
  if (avail == 0 || bytes <= avail / 2) return;
  throw Error::bad_file(component, path,
                        fmt::format("{} needs {}, more than half of the {} of memory available",
                                    what, format_bytes(static_cast<double>(bytes)),
                                    format_bytes(static_cast<double>(avail))));
}

void check_memory_need(std::uint64_t bytes, std::string_view component,
                       const std::filesystem::path& path, std::string_view what) {
  if (bytes <= kAlwaysFits) return;
  const std::uint64_t avail = available_memory_bytes();
  if (avail == 0 || bytes <= avail) return;
  throw Error::bad_file(component, path,
                        fmt::format("{} needs about {}, more than the {} of memory available", what,
                                    format_bytes(static_cast<double>(bytes)),
                                    format_bytes(static_cast<double>(avail))));
}

}  // namespace fragkit
