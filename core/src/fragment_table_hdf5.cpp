#include <fmt/format.h>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fragment_table.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/version.hpp"

namespace fragkit {

namespace {
std::string ds(const char* name) { return std::string(kFragmentGroup) + "/" + name; }

Source parse_source(const std::string& s, const std::string& where) {
  if (s == "experiment") return Source::experiment;
  if (s == "simulation") return Source::simulation;
  if (s == "user") return Source::user;
  throw Error::data(
      where, fmt::format("attribute 'source' = '{}': expected experiment, simulation or user", s));
}
}  // namespace

void write_table_group(const FragmentTable& t, H5Writer& out) {
  t.validate(out.path().string());
  const std::size_t n = t.size();
  out.group(kFragmentGroup);
  out.write(ds("mass"), t.mass);
  out.write(ds("mass_rel"), t.mass_rel);
  out.write(ds("sample"), t.sample);
  if (!t.label.empty()) out.write(ds("label"), t.label);
  if (!t.area_px.empty()) out.write(ds("area_px"), t.area_px);
  if (!t.area_m2.empty()) out.write(ds("area_m2"), t.area_m2);
  if (!t.cx_px.empty()) out.write(ds("cx"), t.cx_px);
  if (!t.cy_px.empty()) out.write(ds("cy"), t.cy_px);
  if (!t.sqrt_I1_I2.empty()) out.write(ds("sqrt_I1_I2"), t.sqrt_I1_I2);
  if (!t.touches_border.empty()) out.write(ds("touches_border"), t.touches_border);
  if (!t.n_particles.empty()) out.write(ds("n_particles"), t.n_particles);
  if (!t.velocity.empty()) {
    std::span<const double> flat(t.velocity.front().data(), 3 * n);
    out.write(ds("velocity"), flat, {n, 3});
  }
  if (!t.phi.empty()) out.write(ds("phi"), t.phi);
  if (!t.sample_names.empty()) out.write_strings(ds("sample_names"), t.sample_names);
  const std::string g = kFragmentGroup;
  out.attribute(g, "source", std::string(to_string(t.source)));
  out.attribute(g, "m0", t.m0);
  out.attribute(g, "detection_limit", t.detection_limit);
  out.attribute(g, "program", t.program);
  out.attribute(g, "version", t.version.empty() ? std::string(FRAGKIT_VERSION) : t.version);
  out.attribute(g, "configuration", t.configuration);
  out.attribute(g, "units",
                std::string("mass: kg; mass_rel: 1; area_px: pixels; area_m2: m^2; "
                            "cx, cy: pixels (x right, y down); velocity: m/s; phi: rad"));
}

void write_table_hdf5(const FragmentTable& t, const std::filesystem::path& path) {
  t.validate(path.string());
  AtomicOutput out(path);
  {
    H5Writer w(out.temp_path());
    write_table_group(t, w);
    w.close();
  }
  out.commit();
}

FragmentTable read_table_group(const H5Reader& in) {
  const std::string where = in.path().string();
  if (!in.has(kFragmentGroup))
    throw Error::bad_file(
        "fragment table", in.path(),
        fmt::format("no group '{}' (not a fragkit fragment table or run file)", kFragmentGroup));
  FragmentTable t;
  t.mass = in.read_doubles(ds("mass"));
  t.mass_rel = in.read_doubles(ds("mass_rel"));
  t.sample = in.read_ints(ds("sample"));
  auto opt_d = [&](const char* name, std::vector<double>& v) {
    if (in.has(ds(name))) v = in.read_doubles(ds(name));
  };
  auto opt_i = [&](const char* name, std::vector<std::int64_t>& v) {
    if (in.has(ds(name))) v = in.read_ints(ds(name));
  };
  opt_i("label", t.label);
  opt_i("area_px", t.area_px);
  opt_d("area_m2", t.area_m2);
  opt_d("cx", t.cx_px);
  opt_d("cy", t.cy_px);
  opt_d("sqrt_I1_I2", t.sqrt_I1_I2);
  if (in.has(ds("touches_border"))) {
    for (auto b : in.read_ints(ds("touches_border"))) t.touches_border.push_back(b != 0);
  }
  opt_i("n_particles", t.n_particles);
  if (in.has(ds("velocity"))) {
    auto dims = in.dims(ds("velocity"));
    if (dims.size() != 2 || dims[1] != 3)
      throw Error::bad_file("fragment table", in.path(),
                            "dataset /fragments/velocity: expected shape (n, 3)");
    auto flat = in.read_doubles(ds("velocity"));
    t.velocity.resize(dims[0]);
    for (std::size_t i = 0; i < dims[0]; ++i)
      for (int k = 0; k < 3; ++k) t.velocity[i][k] = flat[3 * i + k];
  }
  opt_d("phi", t.phi);
  if (in.has(ds("sample_names"))) t.sample_names = in.read_strings(ds("sample_names"));
  const std::string g = kFragmentGroup;
  auto m0 = in.attribute_double(g, "m0");
  if (!m0) throw Error::bad_file("fragment table", in.path(), "missing attribute /fragments@m0");
  t.m0 = *m0;
  t.detection_limit = in.attribute_double(g, "detection_limit").value_or(0.0);
  t.source = parse_source(in.attribute_string(g, "source").value_or("user"), where);
  t.program = in.attribute_string(g, "program").value_or("");
  t.version = in.attribute_string(g, "version").value_or("");
  t.configuration = in.attribute_string(g, "configuration").value_or("");
  t.validate(where);
  return t;
}

FragmentTable read_table_hdf5(const std::filesystem::path& path) {
  H5Reader in(path);
  return read_table_group(in);
}

}  // namespace fragkit
