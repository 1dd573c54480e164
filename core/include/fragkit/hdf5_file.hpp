// A small RAII layer over the HDF5 C API, shared by every module that writes fragkit
// files (fragment tables, simulation run files). Errors name the file and the dataset.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fragkit {

/// Creates (truncates) an HDF5 file for writing. Dataset paths like "fragments/mass"
/// create intermediate groups on demand. Datasets are contiguous, little-endian, and
/// readable by h5py and ParaView. `dims` defaults to one dimension of size v.size().
class H5Writer {
 public:
  explicit H5Writer(const std::filesystem::path& path);
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  void write(std::string_view dataset, std::span<const double> v,
             std::vector<std::size_t> dims = {});
  void write(std::string_view dataset, std::span<const float> v,
             std::vector<std::size_t> dims = {});
  void write(std::string_view dataset, std::span<const std::int64_t> v,
             std::vector<std::size_t> dims = {});
  void write(std::string_view dataset, std::span<const std::int32_t> v,
             std::vector<std::size_t> dims = {});
  void write(std::string_view dataset, std::span<const std::uint8_t> v,
             std::vector<std::size_t> dims = {});
  /// A scalar variable-length UTF-8 string dataset (e.g. the scene text).
  void write_string(std::string_view dataset, const std::string& text);
  /// A 1D dataset of variable-length UTF-8 strings.
  void write_strings(std::string_view dataset, const std::vector<std::string>& texts);
  /// Ensures a group exists (so attributes can be attached before any dataset).
  void group(std::string_view path);
  /// Attributes on an existing object (group or dataset; "/" is the root).
  void attribute(std::string_view object, std::string_view name, double value);
  void attribute(std::string_view object, std::string_view name, std::int64_t value);
  void attribute(std::string_view object, std::string_view name, const std::string& value);
  /// Flushes and closes; further calls throw. Called by the destructor if needed.
  void close();
  const std::filesystem::path& path() const { return path_; }

 private:
  long long file_ = -1;  // hid_t, kept opaque so this header needs no HDF5 include
  std::filesystem::path path_;
  long long prepare(std::string_view dataset);  // creates parent groups, returns parent id
};

/// Opens an existing HDF5 file read-only. Every read checks the dataset's presence,
/// type class and rank and throws fragkit::Error naming file and dataset otherwise.
class H5Reader {
 public:
  explicit H5Reader(const std::filesystem::path& path);
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  /// True when a dataset or group exists at `path` (all intermediate groups too).
  bool has(std::string_view path) const;
  /// Extents of a dataset.
  std::vector<std::size_t> dims(std::string_view dataset) const;
  /// Reads a floating-point dataset (any rank, row-major) as doubles.
  std::vector<double> read_doubles(std::string_view dataset) const;
  /// Reads an integer dataset (any rank, any integer width) as int64.
  std::vector<std::int64_t> read_ints(std::string_view dataset) const;
  std::string read_string(std::string_view dataset) const;
  std::vector<std::string> read_strings(std::string_view dataset) const;
  std::optional<double> attribute_double(std::string_view object, std::string_view name) const;
  std::optional<std::int64_t> attribute_int(std::string_view object, std::string_view name) const;
  std::optional<std::string> attribute_string(std::string_view object, std::string_view name) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  long long file_ = -1;
  std::filesystem::path path_;
};

/// True when the file starts with the HDF5 signature.
bool is_hdf5_file(const std::filesystem::path& path);

}  // namespace fragkit
