// Write-to-temporary-then-rename, so that an interrupted or failed run never leaves
// a file that looks complete.
#pragma once

#include <filesystem>
#include <string_view>

namespace fragkit {

/// Reserves a temporary name beside `final_path` ("<name>.tmp-<pid>-<n>"). Write to
/// temp_path(), then call commit() to rename it into place atomically. If the object
/// is destroyed without commit() (an exception, an early return) the temporary is removed.
class AtomicOutput {
 public:
  explicit AtomicOutput(std::filesystem::path final_path);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  /// Where to write now. Its parent folder is created if missing.
  const std::filesystem::path& temp_path() const { return temp_; }
  /// The name the file will have after commit().
  const std::filesystem::path& final_path() const { return final_; }
  /// Renames the temporary to the final name; throws fragkit::Error (output) on failure.
  void commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

/// Writes `text` to `path` through an AtomicOutput (binary, exactly these bytes). Throws
/// fragkit::Error (output) from `who`, naming the path, when writing or renaming fails.
void write_file_atomically(const std::filesystem::path& path, std::string_view text,
                           std::string_view who);

}  // namespace fragkit
