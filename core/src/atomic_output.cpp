#include "fragkit/atomic_output.hpp"

#include <unistd.h>

#include <atomic>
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
  if (ec) throw Error::output("output", final_, "rename failed: " + ec.message());
  committed_ = true;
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
