#include "fragkit/hdf5_file.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <fstream>

#include "fragkit/error.hpp"
#include "fragkit/memory.hpp"

namespace fragkit {

namespace {

void silence_hdf5() {
  static const bool once = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // we report errors ourselves
    return true;
  }();
  (void)once;
}

// Closes an HDF5 id of any kind at scope exit.
struct Id {
  hid_t id;
  explicit Id(hid_t i) : id(i) {}
  ~Id() {
    if (id < 0) return;
    switch (H5Iget_type(id)) {
      case H5I_DATASET:
        H5Dclose(id);
        break;
      case H5I_GROUP:
        H5Gclose(id);
        break;
      case H5I_DATASPACE:
        H5Sclose(id);
        break;
      case H5I_DATATYPE:
        H5Tclose(id);
        break;
      case H5I_ATTR:
        H5Aclose(id);
        break;
      case H5I_GENPROP_LST:
        H5Pclose(id);
        break;
      default:
        break;
    }
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  operator hid_t() const { return id; }
  bool ok() const { return id >= 0; }
};

std::string clean(std::string_view p) {
  std::string s(p);
  if (s.empty() || s[0] != '/') s.insert(s.begin(), '/');
  return s;
}

hid_t vlen_string_type() {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}

}  // namespace

// ---------------------------------------------------------------- writer

H5Writer::H5Writer(const std::filesystem::path& path) : path_(path) {
  silence_hdf5();
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0)
    throw Error::output("hdf5", path, "H5Fcreate failed (folder missing or not writable?)");
}

H5Writer::~H5Writer() {
  if (file_ >= 0) H5Fclose(file_);
}

void H5Writer::close() {
  if (file_ < 0) return;
  herr_t st = H5Fclose(file_);
  file_ = -1;
  if (st < 0) throw Error::output("hdf5", path_, "H5Fclose failed (disk full?)");
}

long long H5Writer::prepare(std::string_view dataset) {
  if (file_ < 0) throw Error::output("hdf5", path_, "file already closed");
  std::string p = clean(dataset);
  // Create each intermediate group.
  std::size_t pos = 1;
  while ((pos = p.find('/', pos)) != std::string::npos) {
    std::string g = p.substr(0, pos);
    if (H5Lexists(file_, g.c_str(), H5P_DEFAULT) <= 0) {
      hid_t gid = H5Gcreate2(file_, g.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      if (gid < 0) throw Error::output("hdf5", path_, "cannot create group " + g);
      H5Gclose(gid);
    }
    ++pos;
  }
  if (H5Lexists(file_, p.c_str(), H5P_DEFAULT) > 0)
    throw Error::output("hdf5", path_, "dataset " + p + " written twice");
  return file_;
}

namespace {
template <class T>
void write_numeric(long long file, const std::filesystem::path& path, const std::string& name,
                   const T* data, std::size_t n, std::vector<std::size_t> dims, hid_t file_type,
                   hid_t mem_type) {
  if (dims.empty()) dims = {n};
  std::size_t total = 1;
  for (auto d : dims) total *= d;
  if (total != n)
    throw Error::output("hdf5", path, "dataset " + name + ": dims do not match the data size");
  std::vector<hsize_t> h(dims.begin(), dims.end());
  Id space(H5Screate_simple(static_cast<int>(h.size()), h.data(), nullptr));
  Id ds(H5Dcreate2(file, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!ds.ok()) throw Error::output("hdf5", path, "cannot create dataset " + name);
  if (n > 0 && H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw Error::output("hdf5", path, "cannot write dataset " + name);
}
}  // namespace

void H5Writer::write(std::string_view d, std::span<const double> v, std::vector<std::size_t> dims) {
  prepare(d);
  write_numeric(file_, path_, clean(d), v.data(), v.size(), std::move(dims), H5T_IEEE_F64LE,
                H5T_NATIVE_DOUBLE);
}
void H5Writer::write(std::string_view d, std::span<const float> v, std::vector<std::size_t> dims) {
  prepare(d);
  write_numeric(file_, path_, clean(d), v.data(), v.size(), std::move(dims), H5T_IEEE_F32LE,
                H5T_NATIVE_FLOAT);
}
void H5Writer::write(std::string_view d, std::span<const std::int64_t> v,
                     std::vector<std::size_t> dims) {
  prepare(d);
  write_numeric(file_, path_, clean(d), v.data(), v.size(), std::move(dims), H5T_STD_I64LE,
                H5T_NATIVE_INT64);
}
void H5Writer::write(std::string_view d, std::span<const std::int32_t> v,
                     std::vector<std::size_t> dims) {
  prepare(d);
  write_numeric(file_, path_, clean(d), v.data(), v.size(), std::move(dims), H5T_STD_I32LE,
                H5T_NATIVE_INT32);
}
void H5Writer::write(std::string_view d, std::span<const std::uint8_t> v,
                     std::vector<std::size_t> dims) {
  prepare(d);
  write_numeric(file_, path_, clean(d), v.data(), v.size(), std::move(dims), H5T_STD_U8LE,
                H5T_NATIVE_UINT8);
}

void H5Writer::write_string(std::string_view d, const std::string& text) {
  prepare(d);
  std::string name = clean(d);
  Id type(vlen_string_type());
  Id space(H5Screate(H5S_SCALAR));
  Id ds(H5Dcreate2(file_, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  const char* p = text.c_str();
  if (!ds.ok() || H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0)
    throw Error::output("hdf5", path_, "cannot write string dataset " + name);
}

void H5Writer::write_strings(std::string_view d, const std::vector<std::string>& texts) {
  prepare(d);
  std::string name = clean(d);
  Id type(vlen_string_type());
  hsize_t n = texts.size();
  Id space(H5Screate_simple(1, &n, nullptr));
  std::vector<const char*> ptrs;
  for (auto& t : texts) ptrs.push_back(t.c_str());
  Id ds(H5Dcreate2(file_, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!ds.ok() || (n > 0 && H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0))
    throw Error::output("hdf5", path_, "cannot write string dataset " + name);
}

void H5Writer::group(std::string_view path) {
  std::string p = clean(path);
  if (p == "/") return;
  if (H5Lexists(file_, p.c_str(), H5P_DEFAULT) > 0) return;
  prepare(p);
  hid_t gid = H5Gcreate2(file_, p.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (gid < 0) throw Error::output("hdf5", path_, "cannot create group " + p);
  H5Gclose(gid);
}

namespace {
void write_attribute(long long file, const std::filesystem::path& path, std::string_view object,
                     std::string_view name, hid_t file_type, hid_t mem_type, const void* value) {
  std::string obj = clean(object);
  Id o(H5Oopen(file, obj.c_str(), H5P_DEFAULT));
  if (!o.ok())
    throw Error::output("hdf5", path, "attribute " + std::string(name) + ": no object " + obj);
  std::string n(name);
  if (H5Aexists(o, n.c_str()) > 0) H5Adelete(o, n.c_str());
  Id space(H5Screate(H5S_SCALAR));
  Id a(H5Acreate2(o, n.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT));
  if (!a.ok() || H5Awrite(a, mem_type, value) < 0)
    throw Error::output("hdf5", path, "cannot write attribute " + obj + "@" + n);
  H5Oclose(o.id);
  o.id = -1;
}
}  // namespace

void H5Writer::attribute(std::string_view object, std::string_view name, double value) {
  write_attribute(file_, path_, object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}
void H5Writer::attribute(std::string_view object, std::string_view name, std::int64_t value) {
  write_attribute(file_, path_, object, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}
void H5Writer::attribute(std::string_view object, std::string_view name, const std::string& value) {
  Id type(vlen_string_type());
  const char* p = value.c_str();
  write_attribute(file_, path_, object, name, type, type, &p);
}

// ---------------------------------------------------------------- reader

H5Reader::H5Reader(const std::filesystem::path& path) : path_(path) {
  silence_hdf5();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error::missing_file("hdf5", path, "HDF5 file");
  if (!is_hdf5_file(path))
    throw Error::bad_file("hdf5", path, "not an HDF5 file (no HDF5 signature)");
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw Error::bad_file("hdf5", path, "H5Fopen failed (truncated or corrupt file?)");
}

H5Reader::~H5Reader() {
  if (file_ >= 0) H5Fclose(file_);
}

bool H5Reader::has(std::string_view path) const {
  std::string p = clean(path);
  if (p == "/") return true;
  std::size_t pos = 1;
  while (true) {
    pos = p.find('/', pos);
    std::string part = p.substr(0, pos);
    if (H5Lexists(file_, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
    ++pos;
  }
}

namespace {
Id open_dataset(long long file, const std::filesystem::path& path, const H5Reader& r,
                const std::string& name) {
  if (!r.has(name)) throw Error::bad_file("hdf5", path, "missing dataset " + name);
  hid_t id = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (id < 0) throw Error::bad_file("hdf5", path, name + " is not a dataset");
  return Id(id);
}

std::size_t element_count(hid_t ds) {
  Id space(H5Dget_space(ds));
  hssize_t n = H5Sget_simple_extent_npoints(space);
  return n < 0 ? 0 : static_cast<std::size_t>(n);
}

// The declared size, checked against the memory before anything is allocated: a small file
// may declare 1e11 elements (chunked, with a fill value) and would take the machine's memory.
std::size_t checked_count(hid_t ds, const std::filesystem::path& path, const std::string& name,
                          std::size_t bytes_per_element) {
  const std::size_t n = element_count(ds);
  check_read_size(static_cast<std::uint64_t>(n) * bytes_per_element, "hdf5", path,
                  fmt::format("dataset {} (declared with {} elements)", name, n));
  return n;
}
}  // namespace

std::vector<std::size_t> H5Reader::dims(std::string_view dataset) const {
  std::string name = clean(dataset);
  Id ds = open_dataset(file_, path_, *this, name);
  Id space(H5Dget_space(ds));
  int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> d(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, d.data(), nullptr);
  return {d.begin(), d.end()};
}

std::vector<double> H5Reader::read_doubles(std::string_view dataset) const {
  std::string name = clean(dataset);
  Id ds = open_dataset(file_, path_, *this, name);
  Id type(H5Dget_type(ds));
  if (H5Tget_class(type) != H5T_FLOAT)
    throw Error::bad_file("hdf5", path_,
                          "dataset " + name + " has the wrong type: expected floating point");
  std::vector<double> out(checked_count(ds, path_, name, sizeof(double)));
  if (!out.empty() && H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw Error::bad_file("hdf5", path_, "cannot read dataset " + name);
  return out;
}

std::vector<std::int64_t> H5Reader::read_ints(std::string_view dataset) const {
  std::string name = clean(dataset);
  Id ds = open_dataset(file_, path_, *this, name);
  Id type(H5Dget_type(ds));
  if (H5Tget_class(type) != H5T_INTEGER)
    throw Error::bad_file("hdf5", path_,
                          "dataset " + name + " has the wrong type: expected integer");
  std::vector<std::int64_t> out(checked_count(ds, path_, name, sizeof(std::int64_t)));
  if (!out.empty() && H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw Error::bad_file("hdf5", path_, "cannot read dataset " + name);
  return out;
}

std::vector<std::string> H5Reader::read_strings(std::string_view dataset) const {
  std::string name = clean(dataset);
  Id ds = open_dataset(file_, path_, *this, name);
  Id ftype(H5Dget_type(ds));
  if (H5Tget_class(ftype) != H5T_STRING)
    throw Error::bad_file("hdf5", path_,
                          "dataset " + name + " has the wrong type: expected strings");
  // at least a pointer and a std::string per element, or the fixed length
  std::size_t n = checked_count(
      ds, path_, name,
      std::max(sizeof(std::string) + sizeof(char*), static_cast<std::size_t>(H5Tget_size(ftype))));
  std::vector<std::string> out;
  if (H5Tis_variable_str(ftype) > 0) {
    Id mtype(vlen_string_type());
    std::vector<char*> buf(n, nullptr);
    if (n > 0 && H5Dread(ds, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      throw Error::bad_file("hdf5", path_, "cannot read dataset " + name);
    for (char* s : buf) out.emplace_back(s ? s : "");
    Id space(H5Dget_space(ds));
    if (n > 0) H5Dvlen_reclaim(mtype, space, H5P_DEFAULT, buf.data());
  } else {
    std::size_t len = H5Tget_size(ftype);
    std::vector<char> buf(n * len);
    if (n > 0 && H5Dread(ds, ftype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      throw Error::bad_file("hdf5", path_, "cannot read dataset " + name);
    for (std::size_t i = 0; i < n; ++i) {
      const char* s = buf.data() + i * len;
      out.emplace_back(s, strnlen(s, len));
    }
  }
  return out;
}

std::string H5Reader::read_string(std::string_view dataset) const {
  auto v = read_strings(dataset);
  if (v.size() != 1)
    throw Error::bad_file("hdf5", path_, "dataset " + clean(dataset) + ": expected one string");
  return v[0];
}

namespace {
Id open_attribute(long long file, std::string_view object, std::string_view name) {
  std::string obj = clean(object);
  if (obj != "/" && H5Lexists(file, obj.c_str(), H5P_DEFAULT) <= 0) return Id(-1);
  hid_t o = H5Oopen(file, obj.c_str(), H5P_DEFAULT);
  if (o < 0) return Id(-1);
  std::string n(name);
  hid_t a = H5Aexists(o, n.c_str()) > 0 ? H5Aopen(o, n.c_str(), H5P_DEFAULT) : -1;
  H5Oclose(o);
  return Id(a);
}
}  // namespace

std::optional<double> H5Reader::attribute_double(std::string_view object,
                                                 std::string_view name) const {
  Id a = open_attribute(file_, object, name);
  if (!a.ok()) return std::nullopt;
  Id type(H5Aget_type(a));
  auto cls = H5Tget_class(type);
  if (cls != H5T_FLOAT && cls != H5T_INTEGER)
    throw Error::bad_file("hdf5", path_,
                          "attribute " + clean(object) + "@" + std::string(name) +
                              " has the wrong type: expected a number");
  double v = 0;
  if (H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0) return std::nullopt;
  return v;
}

std::optional<std::int64_t> H5Reader::attribute_int(std::string_view object,
                                                    std::string_view name) const {
  Id a = open_attribute(file_, object, name);
  if (!a.ok()) return std::nullopt;
  Id type(H5Aget_type(a));
  if (H5Tget_class(type) != H5T_INTEGER)
    throw Error::bad_file("hdf5", path_,
                          "attribute " + clean(object) + "@" + std::string(name) +
                              " has the wrong type: expected an integer");
  std::int64_t v = 0;
  if (H5Aread(a, H5T_NATIVE_INT64, &v) < 0) return std::nullopt;
  return v;
}

std::optional<std::string> H5Reader::attribute_string(std::string_view object,
                                                      std::string_view name) const {
  Id a = open_attribute(file_, object, name);
  if (!a.ok()) return std::nullopt;
  Id ftype(H5Aget_type(a));
  if (H5Tget_class(ftype) != H5T_STRING)
    throw Error::bad_file("hdf5", path_,
                          "attribute " + clean(object) + "@" + std::string(name) +
                              " has the wrong type: expected a string");
  if (H5Tis_variable_str(ftype) > 0) {
    Id mtype(vlen_string_type());
    char* s = nullptr;
    if (H5Aread(a, mtype, &s) < 0) return std::nullopt;
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  std::size_t len = H5Tget_size(ftype);
  std::string buf(len, '\0');
  if (H5Aread(a, ftype, buf.data()) < 0) return std::nullopt;
  buf.resize(strnlen(buf.c_str(), len));
  return buf;
}

bool is_hdf5_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0;
}

}  // namespace fragkit
