#include "fragkit/sim/io/packing_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <unordered_map>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/bond_gaps.hpp"

namespace fragkit::sim {

namespace {

constexpr const char* kComponent = "packing";

// Splits a line at whitespace and commas; stops at '#'.
std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  auto sep = [](char c) { return c == ' ' || c == '\t' || c == ',' || c == '\r'; };
  while (i < line.size()) {
    while (i < line.size() && sep(line[i])) ++i;
    if (i >= line.size() || line[i] == '#') break;
    std::size_t j = i;
    while (j < line.size() && !sep(line[j]) && line[j] != '#') ++j;
    out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

template <class T>
bool parse_number(std::string_view s, T& v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

std::ifstream open_text(const std::filesystem::path& path, std::string_view what) {
  std::ifstream in(path);
  if (!in || std::filesystem::is_directory(path)) throw Error::missing_file(kComponent, path, what);
  return in;
}

// Writes the statistics as attributes of group g (bond_gap_min, bond_gap_q05, bond_gap_q25,
// bond_gap_median, bond_gap_q75, bond_gap_q95, bond_gap_max [1], beams_per_particle_min,
// beams_per_particle_max, particles_without_beam, and unbonded_delaunay_edges when known).
void write_bond_gap_attributes(const BondGapStats& s, H5Writer& out, const std::string& g) {
  out.attribute(g, "bond_gap_min", s.min);
  out.attribute(g, "bond_gap_q05", s.q05);
  out.attribute(g, "bond_gap_q25", s.q25);
  out.attribute(g, "bond_gap_median", s.median);
  out.attribute(g, "bond_gap_q75", s.q75);
  out.attribute(g, "bond_gap_q95", s.q95);
  out.attribute(g, "bond_gap_max", s.max);
  out.attribute(g, "beams_per_particle_min", s.beams_per_particle_min);
  out.attribute(g, "beams_per_particle_max", s.beams_per_particle_max);
  out.attribute(g, "particles_without_beam", static_cast<std::int64_t>(s.particles_without_beam));
  if (s.unbonded_edges >= 0) out.attribute(g, "unbonded_delaunay_edges", s.unbonded_edges);
}

}  // namespace

TextPacking read_packing_text(const std::filesystem::path& path, double length_unit) {
  if (!(length_unit > 0 && std::isfinite(length_unit)))
    throw Error::parameter("read_packing_text", "length_unit", length_unit,
                           "length_unit > 0 (metres per file unit)");
  std::ifstream in = open_text(path, "packing text file");
  TextPacking out;
  std::unordered_map<std::int64_t, std::size_t> seen;
  std::string line;
  std::size_t line_no = 0, columns = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto f = fields(line);
    if (f.empty()) continue;
    if (columns == 0) {
      if (f.size() != 4 && f.size() != 5)
        throw Error::bad_file(
            kComponent, path,
            fmt::format("line {}: expected 4 columns (x y z r) or 5 (id x y z r), found {}",
                        line_no, f.size()));
      columns = f.size();
    } else if (f.size() != columns) {
      throw Error::bad_file(
          kComponent, path,
          fmt::format("line {}: expected {} columns like the first data line, found {}", line_no,
                      columns, f.size()));
    }
    const std::size_t off = columns - 4;
    if (off == 1) {
      std::int64_t id = 0;
      if (!parse_number(f[0], id))
        throw Error::bad_file(kComponent, path,
                              fmt::format("line {}: id '{}' is not an integer", line_no, f[0]));
      if (auto [it, fresh] = seen.emplace(id, line_no); !fresh)
        throw Error::bad_file(
            kComponent, path,
            fmt::format("line {}: id {} already used on line {}", line_no, id, it->second));
      out.id.push_back(id);
    }
    double v[4];
    static constexpr const char* kName[4] = {"x", "y", "z", "r"};
    for (int k = 0; k < 4; ++k)
      if (!parse_number(f[off + k], v[k]) || !std::isfinite(v[k]))
        throw Error::bad_file(kComponent, path,
                              fmt::format("line {}: {} = '{}' is not a finite number", line_no,
                                          kName[k], f[off + k]));
    if (!(v[3] > 0))
      throw Error::bad_file(kComponent, path,
                            fmt::format("line {}: radius {} must be > 0", line_no, v[3]));
    out.packing.position.push_back({v[0] * length_unit, v[1] * length_unit, v[2] * length_unit});
    out.packing.radius.push_back(v[3] * length_unit);
  }
  if (out.packing.position.empty())
    throw Error::bad_file(kComponent, path,
                          "no particles (expected lines 'x y z r' or 'id x y z r')");
  out.packing.origin = path.string();
  return out;
}

std::vector<BondPair> read_bonds_text(const std::filesystem::path& path, std::size_t particles,
                                      const std::vector<std::int64_t>& id) {
  std::ifstream in = open_text(path, "bond list file");
  std::unordered_map<std::int64_t, std::int32_t> index;
  for (std::size_t k = 0; k < id.size(); ++k) index.emplace(id[k], static_cast<std::int32_t>(k));
  std::vector<BondPair> bonds;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto f = fields(line);
    if (f.empty()) continue;
    if (f.size() != 2 && f.size() != 3)
      throw Error::bad_file(
          kComponent, path,
          fmt::format("line {}: expected 'i j' or 'i j tag', found {} columns", line_no, f.size()));
    std::int32_t ends[2];
    for (int k = 0; k < 2; ++k) {
      std::int64_t v = 0;
      if (!parse_number(f[k], v))
        throw Error::bad_file(kComponent, path,
                              fmt::format("line {}: '{}' is not an integer", line_no, f[k]));
      if (!id.empty()) {
        const auto it = index.find(v);
        if (it == index.end())
          throw Error::bad_file(
              kComponent, path,
              fmt::format("line {}: particle id {} is not in the packing", line_no, v));
        ends[k] = it->second;
      } else {
        if (v < 0 || v >= static_cast<std::int64_t>(particles))
          throw Error::bad_file(
              kComponent, path,
              fmt::format("line {}: index {} outside [0, {})", line_no, v, particles));
        ends[k] = static_cast<std::int32_t>(v);
      }
    }
    if (ends[0] == ends[1])
      throw Error::bad_file(kComponent, path,
                            fmt::format("line {}: particle {} bonded to itself", line_no, f[0]));
    bonds.push_back({std::min(ends[0], ends[1]), std::max(ends[0], ends[1])});
  }
  auto less = [](const BondPair& a, const BondPair& b) {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  };
  std::sort(bonds.begin(), bonds.end(), less);
  bonds.erase(
      std::unique(bonds.begin(), bonds.end(),
                  [](const BondPair& a, const BondPair& b) { return a.i == b.i && a.j == b.j; }),
      bonds.end());
  return bonds;
}

void write_packing_group(const Packing& p, H5Writer& out) {
  const std::string g = kPackingGroup;
  std::vector<double> pos(3 * p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) pos[3 * i + k] = p.position[i][k];
  out.write(g + "/position", std::span<const double>(pos), {p.size(), 3});
  out.write(g + "/radius", std::span<const double>(p.radius));
  std::vector<std::int32_t> b(2 * p.bonds.size());
  for (std::size_t k = 0; k < p.bonds.size(); ++k) {
    b[2 * k] = p.bonds[k].i;
    b[2 * k + 1] = p.bonds[k].j;
  }
  out.write(g + "/bonds", std::span<const std::int32_t>(b), {p.bonds.size(), 2});
  out.attribute(g, "seed", static_cast<std::int64_t>(p.seed));
  out.attribute(g, "origin", p.origin);
  out.attribute(g, "solid_fraction", p.solid_fraction());
  out.attribute(g, "core_solid_fraction", p.core_solid_fraction());
  out.attribute(g, "coordination_number", p.coordination_number());
  // A packing with bad bond indices is written as it is (read_packing_group refuses it).
  const auto n = static_cast<std::int64_t>(p.size());
  if (p.radius.size() == p.size() &&
      std::all_of(p.bonds.begin(), p.bonds.end(),
                  [n](const BondPair& b) { return b.i >= 0 && b.j >= 0 && b.i < n && b.j < n; }))
    write_bond_gap_attributes(bond_gap_stats(p), out, g);
}

Packing read_packing_group(const H5Reader& in) {
  const std::string g = kPackingGroup;
  const std::string where = fmt::format("{}: '{}'", kComponent, in.path().string());
  for (const char* d : {"/position", "/radius"})
    if (!in.has(g + d))
      throw Error::bad_file(kComponent, in.path(), fmt::format("dataset {}{} is missing", g, d));
  const auto dims = in.dims(g + "/position");
  if (dims.size() != 2 || dims[1] != 3)
    throw Error::bad_file(kComponent, in.path(), fmt::format("{}/position must be n x 3", g));
  Packing p;
  const auto pos = in.read_doubles(g + "/position");
  p.position.resize(dims[0]);
  for (std::size_t i = 0; i < dims[0]; ++i)
    p.position[i] = {pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]};
  p.radius = in.read_doubles(g + "/radius");
  if (in.has(g + "/bonds")) {
    const auto bd = in.dims(g + "/bonds");
    if (!(bd.size() == 2 && bd[1] == 2) && !(bd.size() == 2 && bd[0] == 0) &&
        !(bd.size() == 1 && bd[0] == 0))
      throw Error::bad_file(kComponent, in.path(), fmt::format("{}/bonds must be m x 2", g));
    const auto b = in.read_ints(g + "/bonds");
    p.bonds.resize(b.size() / 2);
    for (std::size_t k = 0; k < p.bonds.size(); ++k)
      p.bonds[k] = {static_cast<std::int32_t>(b[2 * k]), static_cast<std::int32_t>(b[2 * k + 1])};
  }
  p.seed = static_cast<std::uint64_t>(in.attribute_int(g, "seed").value_or(0));
  p.origin = in.attribute_string(g, "origin").value_or(in.path().string());
  p.unbonded_edges = in.attribute_int(g, "unbonded_delaunay_edges").value_or(-1);
  p.check(where);
  return p;
}

void write_packing_hdf5(const Packing& packing, const std::filesystem::path& path,
                        const std::string& cache_key) {
  AtomicOutput out(path);
  {
    H5Writer w(out.temp_path());
    write_packing_group(packing, w);
    if (!cache_key.empty()) w.attribute(kPackingGroup, "cache_key", cache_key);
    w.attribute("/", "program", std::string("fragsim"));
    w.close();
  }
  out.commit();
}

Packing read_packing_hdf5(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path))
    throw Error::missing_file(kComponent, path, "packing HDF5 file");
  const H5Reader in(path);
  return read_packing_group(in);
}

Packing read_packing(const std::filesystem::path& path, double length_unit,
                     const std::filesystem::path& bond_file) {
  Packing p;
  std::vector<std::int64_t> id;
  if (std::filesystem::is_regular_file(path) && is_hdf5_file(path)) {
    p = read_packing_hdf5(path);
  } else {
    TextPacking t = read_packing_text(path, length_unit);
    p = std::move(t.packing);
    id = std::move(t.id);
  }
  if (!bond_file.empty()) {
    p.bonds = read_bonds_text(bond_file, p.size(), id);
    p.unbonded_edges = -1;  // a bond list says nothing of the Delaunay edges it left out
  }
  p.check(fmt::format("{}: '{}'", kComponent, path.string()));
  return p;
}

// Bump the version whenever the packer would give a different packing for the same
// parameters (v2: FIRE dt_max 0.4).
// The touching rule and a packer start fraction other than the default add their parameters
// (the default key is unchanged, so caches and the run files' /packing@origin of earlier
// versions stay valid).
std::string packing_cache_key(const SampleParams& s) {
  std::string key = fmt::format(
      "fragkit-packer-v2 sphere_diameter={:.17g} target_particles={} size_spread={:.17g} seed={} ",
      s.sphere_diameter, s.target_particles, s.size_spread, s.seed);
  if (s.packer_start_fraction != SampleParams{}.packer_start_fraction)  // the default: as before
    key += fmt::format("packer_start_fraction={:.17g} ", s.packer_start_fraction);
  if (s.bonding == BondingRule::touching)
    return key + fmt::format("bonding=touching touching_gap={:.17g}", s.touching_gap);
  return key + fmt::format("bond_length_factor={:.17g}", s.bond_length_factor);
}

std::filesystem::path packing_cache_path(const SampleParams& s) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bit
  for (unsigned char c : packing_cache_key(s)) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return std::filesystem::path(s.cache_dir) / fmt::format("packing-{:016x}.h5", h);
}

}  // namespace fragkit::sim
