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
  /// Renames the temporary to the final name; throws fragkit::Error (output) on failure,
  /// keeping the (complete) temporary file and naming it in the message.
  void commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

/// Checks, before any work, that a file can be written at `path` the way AtomicOutput
/// writes it: `path` is not an existing folder (or other non-file), its folder exists or can
/// be created (the nearest existing ancestor is a writable folder), and a file can be created
/// in that folder, tried by creating and removing the temporary name the writer would use.
/// Creates nothing that stays. Throws fragkit::Error (output) "<who> <option>: cannot write
/// '<path>': <reason>" otherwise.
void check_output_file(const std::filesystem::path& path, std::string_view who,
                       std::string_view option);

/// The same for a folder that will receive output files: not an existing file, and it exists
/// and is writable, or it can be created. Throws fragkit::Error (output) naming `option`.
void check_output_folder(const std::filesystem::path& dir, std::string_view who,
                         std::string_view option);

/// Writes `text` to `path` through an AtomicOutput (binary, exactly these bytes). Throws
/// fragkit::Error (output) from `who`, naming the path, when writing or renaming fails.
void write_file_atomically(const std::filesystem::path& path, std::string_view text,
                           std::string_view who);

}  // namespace fragkit
