// pack_sphere: periodic packing -> Delaunay bonds -> carved sphere, with the cache.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/memory.hpp"
#include "fragkit/sim/delaunay_bonds.hpp"
#include "fragkit/sim/io/packing_file.hpp"
#include "fragkit/sim/packer.hpp"

namespace fragkit::sim {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string num(double v) { return fmt::format("{}", v); }  // shortest round-trip text

void check_sample(const SampleParams& s) {
  if (!(s.sphere_diameter > 0 && std::isfinite(s.sphere_diameter)))
    throw Error::parameter("Scene", "sample.sphere_diameter", num(s.sphere_diameter),
                           "sphere_diameter > 0 [m]");
  if (s.target_particles < 1)
    throw Error::parameter("Scene", "sample.target_particles", std::to_string(s.target_particles),
                           "target_particles >= 1");
  if (!(s.packer_start_fraction >= 0.3 && s.packer_start_fraction <= 0.645))
    throw Error::parameter("Scene", "sample.packer_start_fraction", num(s.packer_start_fraction),
                           "0.3 <= packer_start_fraction <= 0.645");
  if (!(s.size_spread >= 0 && s.size_spread < 0.5))
    throw Error::parameter("Scene", "sample.size_spread", num(s.size_spread),
                           "0 <= size_spread < 0.5");
  bond_criterion(s).check();
}

}  // namespace

Packing pack_sphere(const SampleParams& s, PackReport* report, int threads) {
  check_sample(s);
  PackReport rep;
  const std::string key = packing_cache_key(s);
  if (!s.cache_dir.empty()) {
    rep.cache_file = packing_cache_path(s).string();
    if (std::filesystem::is_regular_file(rep.cache_file)) {
      const H5Reader in(rep.cache_file);
      if (in.attribute_string(kPackingGroup, "cache_key").value_or("") == key) {
        Packing p = read_packing_group(in);
        rep.from_cache = true;
        rep.bonded_by_rule = true;
        rep.sphere_solid_fraction = p.solid_fraction();
        rep.core_solid_fraction = p.core_solid_fraction();
        rep.coordination_number = p.coordination_number();
        rep.bulk_solid_fraction =
            in.attribute_double(kPackingGroup, "bulk_solid_fraction").value_or(0.0);
        rep.box_particles =
            static_cast<std::size_t>(in.attribute_int(kPackingGroup, "box_particles").value_or(0));
        if (report) *report = rep;
        return p;
      }
    }
  }

  // Size the periodic box (units: mean diameter) so that the sphere of target_particles
  // fits with a margin of two diameters to every face; <d^3> = 1 + spread^2 for uniform d.
  const auto n_target = static_cast<std::size_t>(s.target_particles);
  const double v_particle = std::numbers::pi / 6 * (1 + s.size_spread * s.size_spread);
  const double phi_sphere = 0.58, phi_bulk = 0.62, margin = 2.0;
  const double r_est = std::cbrt(static_cast<double>(n_target) * v_particle / phi_sphere /
                                 (4.0 / 3.0 * std::numbers::pi));
  const double side = 2 * r_est + 2 * margin;
  const auto n_box =
      static_cast<std::size_t>(std::ceil(phi_bulk * side * side * side / v_particle));

  // Refuse a sample the machine cannot hold before allocating it. Peak resident memory of
  // fragsim pack, measured at N = 2000 and 8000: 0.62 kB per sphere of the periodic box (about
  // 3 N of them); 1 kB each is the estimate, the engine's < 1 kB per kept particle fits in it.
  const double need = 1000.0 * static_cast<double>(n_box);
  const std::uint64_t avail = available_memory_bytes();
  if (avail > 0 && need > static_cast<double>(avail))
    throw Error::parameter(
        "Scene", "sample.target_particles", fmt::format("{}", s.target_particles),
        fmt::format("a sample this machine can hold: packing it needs about {} ({} spheres in "
                    "the periodic box at about 1 kB each), more than the {} of memory available",
                    format_bytes(need), n_box, format_bytes(static_cast<double>(avail))));

  auto t0 = std::chrono::steady_clock::now();
  BoxPackerOptions opt;
  opt.threads = threads;
  opt.start_fraction = s.packer_start_fraction;
  const BoxPacking box = pack_periodic_box_densest(
      n_box, s.size_spread, s.seed, opt, BoxPackerOptions{}.start_fraction,
      "sample.packer_start_fraction", &rep.start_fraction);
  rep.pack_seconds = seconds_since(t0);
  rep.box_particles = n_box;
  rep.bulk_solid_fraction = box.solid_fraction;
  rep.iterations = box.iterations;
  rep.bonded_by_rule = true;

  // Carve: the target_particles spheres whose far side is nearest the box centre.
  const double c = box.box_side / 2;
  std::vector<std::pair<double, std::int32_t>> reach(n_box);
  for (std::size_t i = 0; i < n_box; ++i) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += (box.position[i][k] - c) * (box.position[i][k] - c);
    reach[i] = {std::sqrt(d2) + box.radius[i], static_cast<std::int32_t>(i)};
  }
  std::sort(reach.begin(), reach.end());
  const double r_allowed = c - 1.0;  // keep at least one diameter between sphere and faces
  std::size_t n_keep = std::min(n_target, n_box);
  while (n_keep > 0 && reach[n_keep - 1].first > r_allowed) --n_keep;
  if (n_keep == 0) throw Error::data("packer", "no particle fits in the carved sphere");
  const double r_sphere = reach[n_keep - 1].first;
  std::vector<std::int32_t> keep(n_box, -1);
  for (std::size_t a = 0; a < n_keep; ++a) keep[reach[a].second] = 0;
  std::int32_t next = 0;
  for (auto& k : keep)  // box order is spatially sorted: keep it for locality
    if (k == 0) k = next++;

  t0 = std::chrono::steady_clock::now();
  Packing p;
  p.bonds = delaunay_bonds(box.position, box.radius, bond_criterion(s), keep, &p.unbonded_edges);
  rep.bond_seconds = seconds_since(t0);

  const double scale = s.sphere_diameter / 2 / r_sphere;  // [m per packer unit]
  p.position.resize(n_keep);
  p.radius.resize(n_keep);
  for (std::size_t i = 0; i < n_box; ++i) {
    if (keep[i] < 0) continue;
    for (int k = 0; k < 3; ++k) p.position[keep[i]][k] = (box.position[i][k] - c) * scale;
    p.radius[keep[i]] = box.radius[i] * scale;
  }
  p.seed = s.seed;
  p.origin = key;
  rep.sphere_solid_fraction = p.solid_fraction();
  rep.core_solid_fraction = p.core_solid_fraction();
  rep.coordination_number = p.coordination_number();

  if (!s.cache_dir.empty()) {
    // An unwritable cache folder is an error the user should see, not a silent re-pack.
    AtomicOutput out(rep.cache_file);
    {
      H5Writer w(out.temp_path());
      write_packing_group(p, w);
      w.attribute(kPackingGroup, "cache_key", key);
      w.attribute(kPackingGroup, "bulk_solid_fraction", rep.bulk_solid_fraction);
      w.attribute(kPackingGroup, "box_particles", static_cast<std::int64_t>(rep.box_particles));
      w.close();
    }
    out.commit();
  }
  if (report) *report = rep;
  return p;
}

Packing load_sample(const SampleParams& s, PackReport* report, int threads) {
  const double length_unit = s.packing_length_unit;
  const std::string& bond_file = s.bond_file;
  if (s.packing_file.empty()) return pack_sphere(s, report, threads);
  bond_criterion(s).check();
  Packing p = read_packing(s.packing_file, length_unit, bond_file);
  PackReport rep;
  if (p.bonds.empty() && bond_file.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    p.bonds = delaunay_bonds(p.position, p.radius, bond_criterion(s), {}, &p.unbonded_edges);
    rep.bond_seconds = seconds_since(t0);
    rep.bonded_by_rule = true;
  }
  rep.sphere_solid_fraction = p.solid_fraction();
  rep.core_solid_fraction = p.core_solid_fraction();
  rep.coordination_number = p.coordination_number();
  if (report) *report = rep;
  return p;
}

}  // namespace fragkit::sim
