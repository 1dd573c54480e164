#include "fragkit/atomic_output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include "fragkit/error.hpp"

namespace fragkit {

namespace {
std::atomic<unsigned> counter{0};
}

AtomicOutput::AtomicOutput(std::filesystem::path final_path) : final_(std::move(final_path)) {
  if (final_.empty()) throw Error::output("output", final_, "empty file name");
  std::error_code ec;
  if (final_.has_parent_path()) {
    std::filesystem::create_directories(final_.parent_path(), ec);
    if (ec) throw Error::output("output", final_, "cannot create folder: " + ec.message());
  }
  temp_ = final_;
  temp_ += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void AtomicOutput::commit() {
  std::error_code ec;
  if (!std::filesystem::exists(temp_, ec))
    throw Error::output("output", final_, "nothing was written to " + temp_.string());
  std::filesystem::rename(temp_, final_, ec);
  committed_ = true;  // renamed, or kept under its temporary name: the work is not lost
  if (ec)
    throw Error::output("output", final_,
                        fmt::format("rename failed: {}; the complete result is kept as '{}'",
                                    ec.message(), temp_.string()));
}

namespace {

namespace fs = std::filesystem;

// Creates and removes `probe` (O_EXCL: never an existing file); "" on success, else why not.
std::string try_create(const fs::path& probe) {
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

// The folder a file at `path` goes into ("." for a bare name).
fs::path folder_of(const fs::path& path) {
  return path.has_parent_path() ? path.parent_path() : fs::path(".");
}

// "" when `dir` exists and a file can be created in it, or when it can be created (its
// nearest existing ancestor is a folder a file can be created in); else why not.
std::string folder_problem(const fs::path& dir, const fs::path& probe_name) {
  std::error_code ec;
  fs::path at = dir;
  while (!fs::exists(fs::symlink_status(at, ec)) && at.has_parent_path() && at.parent_path() != at)
    at = at.parent_path();
  if (!fs::exists(at, ec)) at = ".";
  const bool missing = at != dir;
  if (!fs::is_directory(at, ec))
    return missing ? fmt::format("the folder '{}' cannot be created: '{}' is not a folder",
                                 dir.string(), at.string())
                   : fmt::format("'{}' is not a folder", at.string());
  const std::string why = try_create(at / probe_name);
  if (why.empty()) return {};
  return missing ? fmt::format("the folder '{}' cannot be created in '{}': {}", dir.string(),
                               at.string(), why)
                 : fmt::format("no file can be created in the folder '{}': {}", at.string(), why);
}

std::string probe_name(const fs::path& path) {
  return path.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-check";
}

}  // namespace

void check_output_file(const std::filesystem::path& path, std::string_view who,
                       std::string_view option) {
  const std::string component = fmt::format("{} {}", who, option);
  if (path.empty() || !path.has_filename())
    throw Error::output(component, path, "expected a file name");
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (fs::is_directory(st))
    throw Error::output(component, path, "it is a folder, expected a file name");
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw Error::output(component, path, "it exists and is not a regular file");
  const std::string why = folder_problem(folder_of(path), probe_name(path));
  if (!why.empty()) throw Error::output(component, path, why);
}

void check_output_folder(const std::filesystem::path& dir, std::string_view who,
                         std::string_view option) {
  const std::string component = fmt::format("{} {}", who, option);
  if (dir.empty()) throw Error::output(component, dir, "expected a folder name");
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw Error::output(component, dir, "it exists and is not a folder");
  const std::string why =
      folder_problem(dir, ".fragkit-tmp-" + std::to_string(::getpid()) + "-check");
  if (!why.empty()) throw Error::output(component, dir, why);
}

void write_file_atomically(const std::filesystem::path& path, std::string_view text,
                           std::string_view who) {
  AtomicOutput out(path);
  {
    std::ofstream os(out.temp_path(), std::ios::binary);
    os.write(text.data(), static_cast<std::streamsize>(text.size()));
    os.close();
    if (!os) throw Error::output(who, path, "write failed");
  }
  out.commit();
}

}  // namespace fragkit
