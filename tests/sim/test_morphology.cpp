// Morphology of a final state (paper Fig. 1): flattening, lateral extent and contact zone of
// a lattice ball squashed by a known factor (answers from the lattice geometry), an unbroken
// sphere (no flattening, no cracks), broken beams placed along meridional planes (share 1),
// along radii (share 0) and in random directions (1 - cos 30 deg within the binomial error),
// break modes from the bond log, the run-file reader and the refusals of bad input.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/io/run_file.hpp"
#include "fragkit/sim/morphology.hpp"
#include "fragkit/sim/scene_file.hpp"

using namespace fragkit::sim;
namespace fs = std::filesystem;
using Catch::Contains;

namespace {

constexpr double kR = 1e-4;  // particle radius [m]
constexpr double kA =
    2.02 *
    kR;  // lattice spacing [m]: just above one diameter, so no layer lies exactly d above another

// Simple cubic lattice ball: spacing kA, sites (i, j, k) with i^2 + j^2 + k^2 <= n^2.
Packing lattice_ball(int n) {
  Packing p;
  for (int k = -n; k <= n; ++k)
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i)
        if (i * i + j * j + k * k <= n * n) {
          p.position.push_back({kA * i, kA * j, kA * k});
          p.radius.push_back(kR);
        }
  return p;
}

// The final state of an undeformed, unmoved sample: one fragment, beams as the bonds, intact.
FinalState at_rest(const Packing& p) {
  FinalState f;
  for (std::size_t i = 0; i < p.size(); ++i) {
    f.x.push_back(p.position[i][0]), f.y.push_back(p.position[i][1]),
        f.z.push_back(p.position[i][2]);
    f.vx.push_back(0), f.vy.push_back(0), f.vz.push_back(0);
    f.qw.push_back(1), f.qx.push_back(0), f.qy.push_back(0), f.qz.push_back(0);
    f.wx.push_back(0), f.wy.push_back(0), f.wz.push_back(0);
    f.radius.push_back(p.radius[i]);
    f.mass.push_back(1e-9);
    f.fragment.push_back(0);
  }
  for (const auto& b : p.bonds) {
    f.beam_i.push_back(b.i), f.beam_j.push_back(b.j);
    f.beam_intact.push_back(1);
    f.beam_rest_length.push_back(2 * kR);
    f.beam_heal_count.push_back(0);
  }
  return f;
}

// Nearest-neighbour bonds of the lattice (distance kA).
void bond_neighbours(Packing& p) {
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += std::pow(p.position[b][c] - p.position[a][c], 2);
      if (std::abs(std::sqrt(d2) - kA) < 1e-3 * kR)
        p.bonds.push_back({static_cast<std::int32_t>(a), static_cast<std::int32_t>(b)});
    }
}

// Pairs of particles far above an anchor ball, each pair one bond along a direction chosen by
// `direction(midpoint)`; the anchor (a single particle at the origin) makes the lowest point.
struct Pairs {
  Packing p;
  std::size_t first_bond = 0;
};
template <class Dir>
Pairs pairs_above(int count, Dir direction, std::uint64_t seed) {
  Pairs out;
  out.p.position.push_back({0, 0, 0});
  out.p.radius.push_back(kR);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < count; ++k) {
    // midpoints spread over a ring-shaped shell well off the axis, at least 10 d above the anchor
    const double phi = std::numbers::pi * (u(rng) + 1.0);
    const double rho = 40 * kR * (1.5 + 0.5 * u(rng));
    const double z = 60 * kR + 20 * kR * (u(rng) + 1.0);
    const std::array<double, 3> mid{rho * std::cos(phi), rho * std::sin(phi), z};
    const std::array<double, 3> n = direction(mid, rng);
    const auto i = static_cast<std::int32_t>(out.p.size());
    out.p.position.push_back({mid[0] - kR * n[0], mid[1] - kR * n[1], mid[2] - kR * n[2]});
    out.p.position.push_back({mid[0] + kR * n[0], mid[1] + kR * n[1], mid[2] + kR * n[2]});
    out.p.radius.push_back(kR), out.p.radius.push_back(kR);
    out.p.bonds.push_back({i, i + 1});
  }
  return out;
}

// Marks every beam broken.
void break_all(FinalState& f) {
  for (auto& b : f.beam_intact) b = 0;
}

// The centre of mass of pairs_above samples is not on the z axis; e_phi is about the axis
// through it, so directions are built about that axis: a sample symmetric enough that the
// centroid is at the origin is simpler. Mirror each pair through the z axis to get it.
Pairs mirrored(Pairs s) {
  const std::size_t n = s.p.size();
  const std::size_t bonds = s.p.bonds.size();
  for (std::size_t i = 1; i < n; ++i) {
    s.p.position.push_back({-s.p.position[i][0], -s.p.position[i][1], s.p.position[i][2]});
    s.p.radius.push_back(kR);
  }
  for (std::size_t b = 0; b < bonds; ++b)
    s.p.bonds.push_back({static_cast<std::int32_t>(s.p.bonds[b].i + n - 1),
                         static_cast<std::int32_t>(s.p.bonds[b].j + n - 1)});
  return s;
}

std::array<double, 3> hoop(const std::array<double, 3>& m) {
  const double rho = std::hypot(m[0], m[1]);
  return {-m[1] / rho, m[0] / rho, 0.0};
}

fs::path scratch(const std::string& name) {
  fs::create_directories(fs::path(FRAGKIT_TEST_TMP) / "morphology");
  return fs::path(FRAGKIT_TEST_TMP) / "morphology" / name;
}

}  // namespace

TEST_CASE("Morphology: an unbroken, undeformed sphere has flattening 0 and no cracks",
          "[sim][morphology]") {
  Packing p = lattice_ball(4);
  bond_neighbours(p);
  const FinalState f = at_rest(p);
  const Morphology m = measure_morphology(f, p);
  CHECK(m.particles == static_cast<std::int64_t>(p.size()));
  CHECK(m.initial_diameter == Approx(2 * 4 * kA + 2 * kR).epsilon(1e-12));
  CHECK(m.flattening == Approx(0.0).margin(1e-12));
  // the widest direction of a cubic lattice ball is an axis: (i + j)^2 / 2 <= i^2 + j^2 <= n^2
  CHECK(m.lateral_ratio == Approx(1.0).epsilon(1e-12));
  CHECK(m.contact_radius == Approx(m.contact_radius_initial).epsilon(1e-12));
  CHECK(m.cracks == 0);
  CHECK(m.meridional_share == 0.0);
  CHECK(m.largest_mass_fraction == Approx(1.0));
  CHECK(m.tilt_deg == Approx(0.0).margin(1e-9));
  CHECK(m.region_beams > 0);
  CHECK(morphology_report(m).find("cracks        none above the contact zone") !=
        std::string::npos);
  // the lattice ball is centred on the origin, so it reaches below the wall plane z = 0
  CHECK(morphology_report(m).find("(still pressed on the wall: not the permanent shape)") !=
        std::string::npos);
}

TEST_CASE(
    "Morphology: a lattice ball squashed by a factor f gives the lattice's flattening and contact "
    "zone",
    "[sim][morphology]") {
  const int n = 5;
  const Packing p = lattice_ball(n);
  for (const double f_z : {0.9, 0.7, 0.55}) {
    const double s = 1.0 / std::sqrt(f_z);  // lateral stretch at constant volume
    FinalState f = at_rest(p);
    const double zmin = -kA * n;
    for (std::size_t i = 0; i < p.size(); ++i) {
      f.x[i] *= s, f.y[i] *= s;
      f.z[i] = zmin + f_z * (f.z[i] - zmin) + 2e-3;  // squashed onto its bottom and lifted 2 mm
    }
    const Morphology m = measure_morphology(f, p);
    const double span = kA * 2 * n, D = span + 2 * kR;
    CHECK(m.height == Approx(f_z * span + 2 * kR).epsilon(1e-12));
    CHECK(m.flattening == Approx(1.0 - (f_z * span + 2 * kR) / D).epsilon(1e-12));
    CHECK(m.lateral_ratio == Approx((s * span + 2 * kR) / D).epsilon(1e-12));
    CHECK(m.lowest_point == Approx(2e-3 + zmin - kR).epsilon(1e-12));
    // contact zone: layers whose bottoms lie within d = 2r of the lowest: layer -n (one site)
    // and, with the squashed spacing f kA < 2r, layer -n + 1 (i^2 + j^2 <= 2n - 1)
    int max_ij2 = 0, sites = 1;
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i)
        if (i * i + j * j <= 2 * n - 1) max_ij2 = std::max(max_ij2, i * i + j * j), ++sites;
    const double a = s * kA * std::sqrt(static_cast<double>(max_ij2)) + kR;
    CHECK(m.contact_particles == sites);
    CHECK(m.contact_radius == Approx(a).epsilon(1e-12));
    CHECK(m.contact_ratio == Approx(a / (0.5 * D)).epsilon(1e-12));
    // initially only the single lowest site lies within one diameter of the bottom
    CHECK(m.contact_radius_initial == Approx(kR).epsilon(1e-12));
    CHECK(m.tilt_deg == Approx(0.0).margin(1e-6));
    CHECK(morphology_report(m).find("still pressed") == std::string::npos);  // lifted off the wall

    // the same squashed ball tumbling: rotated 40 deg about x and moved; measured in its body frame
    const double t = 40 * std::numbers::pi / 180;
    FinalState g = f;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double y = f.y[i], z = f.z[i];
      g.y[i] = std::cos(t) * y - std::sin(t) * z + 3e-3;
      g.z[i] = std::sin(t) * y + std::cos(t) * z + 2e-3;
    }
    const Morphology r = measure_morphology(g, p);
    CHECK(r.tilt_deg == Approx(40.0).epsilon(1e-9));
    CHECK(r.flattening == Approx(m.flattening).epsilon(1e-9));
    CHECK(r.lateral_ratio == Approx(m.lateral_ratio).epsilon(1e-9));
    CHECK(r.contact_particles == m.contact_particles);
    CHECK(r.contact_radius == Approx(m.contact_radius).epsilon(1e-9));
  }
}

TEST_CASE("Morphology: broken beams along meridional planes give share 1, radial ones share 0",
          "[sim][morphology]") {
  auto along_hoop = [](const std::array<double, 3>& m, std::mt19937_64&) { return hoop(m); };
  auto along_radius = [](const std::array<double, 3>& m, std::mt19937_64&) {
    const double rho = std::hypot(m[0], m[1]);
    return std::array<double, 3>{m[0] / rho, m[1] / rho, 0.0};
  };
  // tilted by 25 deg out of the hoop direction towards z: still meridional (< 30 deg)
  auto tilted = [](const std::array<double, 3>& m, std::mt19937_64&) {
    const auto h = hoop(m);
    const double c = std::cos(25 * std::numbers::pi / 180),
                 s = std::sin(25 * std::numbers::pi / 180);
    return std::array<double, 3>{c * h[0], c * h[1], s};
  };
  struct Case {
    const char* name;
    double share;
  };
  for (const auto& [name, want] :
       {Case{"hoop", 1.0}, Case{"radial", 0.0}, Case{"tilted 25 deg", 1.0}}) {
    INFO(name);
    const std::string nm = name;
    const Pairs s = mirrored(nm == "hoop"     ? pairs_above(200, along_hoop, 3)
                             : nm == "radial" ? pairs_above(200, along_radius, 3)
                                              : pairs_above(200, tilted, 3));
    FinalState f = at_rest(s.p);
    break_all(f);
    const Morphology m = measure_morphology(f, s.p);
    CHECK(m.cracks == 400);
    CHECK(m.meridional_share == want);
    CHECK(m.region_meridional_share == want);
    CHECK(m.cracks_mode_unknown == 400);  // no bond log given
  }
}

TEST_CASE(
    "Morphology: random bond directions give the isotropic share 1 - cos 30 deg within the "
    "binomial error",
    "[sim][morphology]") {
  auto random_dir = [](const std::array<double, 3>&, std::mt19937_64& rng) {
    std::normal_distribution<double> g;  // isotropic: normalised Gaussian vector
    std::array<double, 3> v{g(rng), g(rng), g(rng)};
    const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    return std::array<double, 3>{v[0] / l, v[1] / l, v[2] / l};
  };
  for (const std::uint64_t seed : {11u, 12u, 13u}) {
    const Pairs s = mirrored(pairs_above(2000, random_dir, seed));
    FinalState f = at_rest(s.p);
    break_all(f);
    const Morphology m = measure_morphology(f, s.p);
    REQUIRE(m.cracks == 4000);
    const double sigma =
        std::sqrt(kIsotropicMeridionalShare * (1 - kIsotropicMeridionalShare) / 4000.0);
    CHECK(std::abs(m.meridional_share - kIsotropicMeridionalShare) < 3 * sigma);
    CHECK(m.meridional_share_error ==
          Approx(std::sqrt(m.meridional_share * (1 - m.meridional_share) / 4000.0)));
  }
}

TEST_CASE(
    "Morphology: cracks are broken beams above the contact zone, modes from the last break in the "
    "bond log",
    "[sim][morphology]") {
  Packing p = lattice_ball(3);
  bond_neighbours(p);
  FinalState f = at_rest(p);
  const double low = -kA * 3 - kR, d = 2 * kR;
  // break every beam; count those with both ends' bottoms at least d above the lowest point
  break_all(f);
  std::int64_t above = 0;
  for (const auto& b : p.bonds)
    if (p.position[b.i][2] - kR >= low + d && p.position[b.j][2] - kR >= low + d) ++above;
  // re-heal beam 0 if it is above: healed beams are intact, not cracks
  BondLog log;
  auto event = [&](std::size_t b, BondEventKind k) {
    log.time.push_back(0), log.step.push_back(0), log.x.push_back(0), log.y.push_back(0),
        log.z.push_back(0);
    log.i.push_back(p.bonds[b].i), log.j.push_back(p.bonds[b].j),
        log.kind.push_back(static_cast<std::int8_t>(k));
  };
  std::int64_t stretch = 0, bend = 0;
  for (std::size_t b = 0; b < p.bonds.size(); ++b) {
    // beams of even index: bent first, then stretched (the last break counts); odd: bent
    if (b % 2 == 0) event(b, BondEventKind::broken_bending), event(b, BondEventKind::healed);
    event(b, b % 2 == 0 ? BondEventKind::broken_stretching : BondEventKind::broken_bending);
    const bool up =
        p.position[p.bonds[b].i][2] - kR >= low + d && p.position[p.bonds[b].j][2] - kR >= low + d;
    if (up) (b % 2 == 0 ? stretch : bend) += 1;
  }
  Morphology m = measure_morphology(f, p, &log);
  CHECK(m.cracks == above);
  CHECK(m.region_beams == above);
  CHECK(m.cracks_stretching == stretch);
  CHECK(m.cracks_bending == bend);
  CHECK(m.cracks_mode_unknown == 0);
  // a beam appended by healing.any_touching_pair that never healed is no crack; one that healed
  // and broke again is
  f.beam_i.push_back(p.bonds.back().i), f.beam_j.push_back(p.bonds.back().j);
  f.beam_intact.push_back(0), f.beam_rest_length.push_back(2 * kR), f.beam_heal_count.push_back(0);
  CHECK(measure_morphology(f, p, &log).cracks == above);
  f.beam_heal_count.back() = 1;
  const bool last_up = p.position[p.bonds.back().i][2] - kR >= low + d &&
                       p.position[p.bonds.back().j][2] - kR >= low + d;
  CHECK(measure_morphology(f, p, &log).cracks == above + (last_up ? 1 : 0));
}

TEST_CASE(
    "Morphology: the largest fragment is fragment 0, debris elsewhere changes neither h nor the "
    "lateral extent",
    "[sim][morphology]") {
  const Packing p = lattice_ball(3);
  FinalState f = at_rest(p);
  // one particle thrown 10 cm sideways and up: another fragment
  f.x[5] = 0.1, f.z[5] = 0.05, f.fragment[5] = 1;
  const Morphology m = measure_morphology(f, p);
  CHECK(m.largest_particles == static_cast<std::int64_t>(p.size()) - 1);
  CHECK(m.largest_mass_fraction == Approx(1.0 - 1.0 / p.size()));
  CHECK(m.height == Approx(m.initial_diameter));  // site 5 is not an extreme of the ball in z
  CHECK(m.lateral_ratio < 1.0 + 1e-12);
}

TEST_CASE("Morphology: bad input is refused naming what is wrong", "[sim][morphology]") {
  Packing p = lattice_ball(2);
  bond_neighbours(p);
  FinalState f = at_rest(p);
  SECTION("particle counts differ") {
    Packing q = p;
    q.position.pop_back(), q.radius.pop_back();
    q.bonds.clear();
    CHECK_THROWS_WITH(measure_morphology(f, q),
                      Contains("the initial sample has") && Contains("the final state"));
  }
  SECTION("a column of the wrong length") {
    f.mass.pop_back();
    CHECK_THROWS_WITH(measure_morphology(f, p), Contains("final state column mass has"));
  }
  SECTION("beams of another sample") {
    std::swap(f.beam_j[0], f.beam_j[1]);
    CHECK_THROWS_WITH(measure_morphology(f, p),
                      Contains("final state and sample of different runs?"));
  }
  SECTION("no largest fragment") {
    for (auto& id : f.fragment) id = 1;
    CHECK_THROWS_WITH(measure_morphology(f, p), Contains("no particle belongs to fragment 0"));
  }
  SECTION("bad parameters") {
    MorphologyParams par;
    par.meridional_angle_deg = 90;
    CHECK_THROWS_WITH(measure_morphology(f, p, nullptr, par),
                      Contains("meridional_angle_deg = 90") && Contains("in (0, 90) degrees"));
    par = {};
    par.lateral_directions = 0;
    CHECK_THROWS_WITH(measure_morphology(f, p, nullptr, par), Contains("lateral_directions = 0"));
  }
  SECTION("a missing run file and a file that is not HDF5") {
    CHECK_THROWS_WITH(read_morphology(scratch("no_such_run.h5")),
                      Contains("no_such_run.h5") && Contains("does not exist"));
    const fs::path txt = scratch("not_hdf5.h5");
    std::ofstream(txt) << "plain text\n";
    CHECK_THROWS_WITH(read_morphology(txt),
                      Contains("not_hdf5.h5") && Contains("not an HDF5 file"));
  }
}

TEST_CASE(
    "Morphology: read_morphology of a run file equals measure_morphology of its final state, CSV "
    "row",
    "[sim][morphology]") {
  Scene scene = default_scene();
  scene.sample.target_particles = 60;
  scene.integration.max_time = 5e-6;
  scene.integration.threads = 1;
  scene.output.progress = false;
  Packing p = lattice_ball(2);
  bond_neighbours(p);
  RunResult r;
  r.final_state = at_rest(p);
  r.final_state.z[0] += 1e-5;  // the lowest site lifted: h shrinks, flattening > 0
  r.final_state.beam_intact[0] = 0;
  r.summary.steps = 10;
  r.summary.energy_input = 2.0;
  r.series.time = {0.0, 1e-6};
  r.series.kinetic_translational = {2.0, 1.5};
  r.series.kinetic_rotational = {0.0, 0.1};
  for (auto* c : {&r.series.beam_elastic, &r.series.contact_elastic, &r.series.dissipated,
                  &r.series.broken_beam_energy, &r.series.wall_force})
    *c = {0.0, 0.0};
  r.series.step = {0, 10};
  r.series.broken = {0, 1};
  r.series.healed = {0, 0};
  r.bond_log.time = {1e-7};
  r.bond_log.step = {3};
  r.bond_log.i = {p.bonds[0].i};
  r.bond_log.j = {p.bonds[0].j};
  r.bond_log.x = {0}, r.bond_log.y = {0}, r.bond_log.z = {0};
  r.bond_log.kind = {static_cast<std::int8_t>(BondEventKind::broken_stretching)};
  const fs::path file = scratch("morph_run.h5");
  write_run_file(file, scene, p, r);

  const MorphologyRow row = read_morphology(file);
  const Morphology want = measure_morphology(r.final_state, p, &r.bond_log);
  CHECK(row.morphology.flattening == want.flattening);
  CHECK(row.morphology.cracks == want.cracks);
  CHECK(row.morphology.cracks_stretching == want.cracks_stretching);
  CHECK(row.morphology.contact_radius == want.contact_radius);
  CHECK(row.kinetic_kept == Approx(0.8));
  CHECK(row.impact_velocity == 75.0);
  CHECK(row.fragments == 1);
  CHECK(row.scene == "default");
  const std::string line = morphology_csv_line(row);
  const std::string head = morphology_csv_header();
  CHECK(std::count(line.begin(), line.end(), ',') == std::count(head.begin(), head.end(), ','));
  CHECK(want.flattening > 0);
  const fs::path csv = scratch("morph.csv");
  write_morphology_csv(csv, {row, row});
  std::ifstream in(csv);
  std::string header, l1, l2, extra;
  std::getline(in, header), std::getline(in, l1), std::getline(in, l2);
  CHECK(header == morphology_csv_header());
  CHECK(l1 == line);
  CHECK(l2 == line);
  CHECK(!std::getline(in, extra));
}
