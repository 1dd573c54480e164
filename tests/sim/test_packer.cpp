// Packer: reproducible, dense, overlap-free, carved into the requested sphere, cached.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "fragkit/error.hpp"
#include "fragkit/memory.hpp"
#include "fragkit/sim/packer.hpp"

using namespace fragkit::sim;

namespace {

// Smallest d_ij / (r_i + r_j) over all pairs of a periodic box (brute force).
double min_contact_ratio(const BoxPacking& b) {
  double worst = 1e300;
  const double L = b.box_side;
  for (std::size_t i = 0; i < b.position.size(); ++i)
    for (std::size_t j = i + 1; j < b.position.size(); ++j) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        double d = b.position[i][k] - b.position[j][k];
        d -= L * std::nearbyint(d / L);
        d2 += d * d;
      }
      worst = std::min(worst, std::sqrt(d2) / (b.radius[i] + b.radius[j]));
    }
  return worst;
}

double min_contact_ratio(const Packing& p) {
  double worst = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k)
        d2 += (p.position[i][k] - p.position[j][k]) * (p.position[i][k] - p.position[j][k]);
      worst = std::min(worst, std::sqrt(d2) / (p.radius[i] + p.radius[j]));
    }
  return worst;
}

SampleParams small_sample() {
  SampleParams s;
  s.sphere_diameter = 4e-3;
  s.target_particles = 150;
  s.size_spread = 0.05;
  s.seed = 11;
  return s;
}

}  // namespace

TEST_CASE("Packer: the same seed gives the same box packing, another seed a different one",
          "[sim][packer]") {
  const BoxPacking a = pack_periodic_box(300, 0.05, 5);
  const BoxPacking b = pack_periodic_box(300, 0.05, 5);
  const BoxPacking c = pack_periodic_box(300, 0.05, 6);
  REQUIRE(a.position.size() == 300);
  CHECK(a.position == b.position);
  CHECK(a.radius == b.radius);
  CHECK(a.position != c.position);
}

TEST_CASE("Packer: the result does not depend on the thread count", "[sim][packer]") {
  BoxPackerOptions one, two;
  one.threads = 1;
  two.threads = 2;
  one.parallel_threshold = two.parallel_threshold = 0;  // threads even for this small box
  const BoxPacking a = pack_periodic_box(150, 0.05, 9, one);
  const BoxPacking b = pack_periodic_box(150, 0.05, 9, two);
  CHECK(a.position == b.position);
  CHECK(a.radius == b.radius);
}

TEST_CASE(
    "Packer: a periodic box of 800 spheres is dense (0.60-0.65), overlap-free, radii within the "
    "spread",
    "[sim][packer]") {
  const double spread = 0.05;
  const BoxPacking b = pack_periodic_box(800, spread, 3);
  CHECK(b.solid_fraction >= 0.60);
  CHECK(b.solid_fraction <= 0.65);
  // solid_fraction is what the radii and the box say
  double v = 0;
  for (double r : b.radius) v += 4.0 / 3.0 * M_PI * r * r * r;
  CHECK(v / std::pow(b.box_side, 3) == Approx(b.solid_fraction).epsilon(1e-12));
  CHECK(min_contact_ratio(b) >= 1.0 - 1e-12);
  const auto [lo, hi] = std::minmax_element(b.radius.begin(), b.radius.end());
  CHECK(*hi / *lo <= (1 + spread) / (1 - spread) * (1 + 1e-12));
  CHECK(*hi / *lo > 1.05);  // the distribution is actually spread
  for (const auto& p : b.position)
    for (double c : p) {
      CHECK(c >= 0);
      CHECK(c < b.box_side);
    }
}

TEST_CASE(
    "Packer: the carved sample has N particles inside the sphere of diameter D about the origin",
    "[sim][packer]") {
  const SampleParams s = small_sample();
  PackReport rep;
  const Packing p = pack_sphere(s, &rep);
  REQUIRE(p.size() == 150);
  CHECK(p.radius.size() == 150);
  double reach = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    reach = std::max(
        reach, std::hypot(p.position[i][0], p.position[i][1], p.position[i][2]) + p.radius[i]);
  CHECK(reach ==
        Approx(s.sphere_diameter / 2).epsilon(1e-12));  // the outermost particle touches the sphere
  CHECK(min_contact_ratio(p) >= 1.0 - 1e-12);
  CHECK(rep.box_particles > 150);
  CHECK(rep.bulk_solid_fraction >= 0.60);
  CHECK(rep.bulk_solid_fraction <= 0.65);
  CHECK(rep.sphere_solid_fraction == Approx(p.solid_fraction()));
  CHECK(rep.sphere_solid_fraction >
        0.30);  // far below bulk: the surface layer of a 150-particle sphere
  CHECK(rep.sphere_solid_fraction < rep.bulk_solid_fraction);
  // bonds: valid, no longer than bond_length_factor x touching distance, dense network
  p.check("test");
  for (const auto& b : p.bonds) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += std::pow(p.position[b.j][k] - p.position[b.i][k], 2);
    CHECK(std::sqrt(d2) <= s.bond_length_factor * (p.radius[b.i] + p.radius[b.j]) * (1 + 1e-12));
  }
  CHECK(p.coordination_number() == Approx(2.0 * p.bonds.size() / p.size()));
  CHECK(p.coordination_number() > 8);
  CHECK(p.coordination_number() < 16);
  CHECK(p.seed == s.seed);
  // reproducible
  const Packing q = pack_sphere(s);
  CHECK(q.position == p.position);
  CHECK(q.bonds.size() == p.bonds.size());
}

TEST_CASE("Packer: touching bonding keeps the positions and bonds only near-contacts",
          "[sim][packer]") {
  SampleParams s = small_sample();
  const Packing all = pack_sphere(s);
  s.bonding = BondingRule::touching;
  s.touching_gap = 0.005;
  const Packing touching = pack_sphere(s);
  CHECK(touching.position == all.position);
  CHECK(touching.radius == all.radius);
  REQUIRE_FALSE(touching.bonds.empty());
  CHECK(touching.bonds.size() < all.bonds.size());
  for (const auto& b : touching.bonds) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k)
      d2 += std::pow(touching.position[b.j][k] - touching.position[b.i][k], 2);
    CHECK(std::sqrt(d2) / (touching.radius[b.i] + touching.radius[b.j]) - 1 < 0.005 + 1e-12);
  }
  // every touching bond is a Delaunay bond too (the edges are the same, the rule stricter)
  std::size_t found = 0;
  for (const auto& b : touching.bonds)
    for (const auto& a : all.bonds)
      if (a.i == b.i && a.j == b.j) {
        ++found;
        break;
      }
  CHECK(found == touching.bonds.size());
  s.touching_gap = -1;
  CHECK_THROWS_WITH(pack_sphere(s), Catch::Contains("sample.touching_gap = -1"));
}

TEST_CASE("Packer: a denser gas packs denser, one that does not relax is retried 0.0025 lower",
          "[sim][packer]") {
  // 300 spheres, seed 3: the gases at 0.635 and 0.6325 do not relax within the iteration
  // budget, 0.63 does
  BoxPackerOptions o;
  o.threads = 1;
  o.start_fraction = 0.635;
  double used = 0;
  const BoxPacking b =
      pack_periodic_box_densest(300, 0.05, 3, o, 0.625, "sample.packer_start_fraction", &used);
  CHECK(used == Approx(0.63).margin(1e-12));
  CHECK(b.solid_fraction > 0.625);  // the default gas gives 0.621
  CHECK(min_contact_ratio(b) >= 1.0 - 1e-12);
  o.start_fraction = used;  // the same packing as asking for that gas directly
  CHECK(pack_periodic_box(300, 0.05, 3, o).position == b.position);
  // none relaxes down to the floor: the key is named with what was tried
  o.start_fraction = 0.645;
  CHECK_THROWS_WITH(
      pack_periodic_box_densest(300, 0.05, 3, o, 0.645, "sample.packer_start_fraction"),
      Catch::Contains("Scene::sample.packer_start_fraction = 0.645") &&
          Catch::Contains("none did down to 0.645 (300 spheres, seed 3)"));
  // through the scene: the report says which gas was used; the default is 0.625
  SampleParams s = small_sample();
  PackReport def;
  pack_sphere(s, &def);
  CHECK(def.start_fraction == 0.625);
  s.packer_start_fraction = 0.7;
  CHECK_THROWS_WITH(pack_sphere(s), Catch::Contains("sample.packer_start_fraction = 0.7"));
}

TEST_CASE("Packer: the cache returns the identical packing and is keyed by the parameters",
          "[sim][packer]") {
  SampleParams s = small_sample();
  s.target_particles = 60;
  s.cache_dir = std::string(FRAGKIT_TEST_TMP) + "/packer-cache";
  std::filesystem::remove_all(s.cache_dir);
  PackReport r1, r2, r3;
  const Packing a = pack_sphere(s, &r1);
  CHECK_FALSE(r1.from_cache);
  CHECK(std::filesystem::is_regular_file(r1.cache_file));
  const Packing b = pack_sphere(s, &r2);
  CHECK(r2.from_cache);
  CHECK(r2.cache_file == r1.cache_file);
  CHECK(b.position == a.position);
  CHECK(b.radius == a.radius);
  REQUIRE(b.bonds.size() == a.bonds.size());
  for (std::size_t k = 0; k < a.bonds.size(); ++k)
    CHECK((b.bonds[k].i == a.bonds[k].i && b.bonds[k].j == a.bonds[k].j));
  CHECK(r2.bulk_solid_fraction == r1.bulk_solid_fraction);
  s.seed += 1;
  const Packing c = pack_sphere(s, &r3);
  CHECK_FALSE(r3.from_cache);
  CHECK(r3.cache_file != r1.cache_file);
  CHECK(c.position != a.position);
}

TEST_CASE("Packer: bad sample parameters are refused with the key and rule", "[sim][packer]") {
  SampleParams s = small_sample();
  s.size_spread = 0.6;
  CHECK_THROWS_WITH(pack_sphere(s), Catch::Contains("Scene::sample.size_spread = 0.6") &&
                                        Catch::Contains("0 <= size_spread < 0.5"));
  s = small_sample();
  s.sphere_diameter = -1;
  CHECK_THROWS_WITH(pack_sphere(s), Catch::Contains("sample.sphere_diameter = -1"));
  CHECK_THROWS_WITH(pack_periodic_box(0, 0.05, 1), Catch::Contains("n >= 1"));
}

TEST_CASE("Packer: a sample larger than the memory is refused before packing", "[sim][packer]") {
  // N = 1e8 needs about 3e8 box spheres at ~1 kB: 300 GB. Only meaningful (and only safe)
  // where that does not fit.
  SampleParams s;
  s.target_particles = 100000000;
  const std::uint64_t avail = fragkit::available_memory_bytes();
  if (avail == 0 || avail > 300e9) {
    WARN("available memory unknown or above 300 GB: not run");
    return;
  }
  CHECK_THROWS_WITH(pack_sphere(s), Catch::Contains("sample.target_particles = 100000000") &&
                                        Catch::Contains("memory available") &&
                                        Catch::Contains("spheres in the periodic box"));
}

TEST_CASE("Packer: N = 24 000 sphere (figures for the report)", "[sim][packer][slow]") {
  SampleParams s;
  s.target_particles = 24000;
  PackReport rep;
  const Packing p = pack_sphere(s, &rep);
  WARN("N = " << p.size() << ", box " << rep.box_particles << ", bulk solid fraction "
              << rep.bulk_solid_fraction << ", sphere " << rep.sphere_solid_fraction << ", core "
              << rep.core_solid_fraction << ", coordination " << rep.coordination_number
              << ", bonds " << p.bonds.size() << ", pack " << rep.pack_seconds << " s, Delaunay "
              << rep.bond_seconds << " s, " << rep.iterations << " iterations");
  CHECK(p.size() == 24000);
  CHECK(rep.bulk_solid_fraction >= 0.60);
  CHECK(rep.bulk_solid_fraction <= 0.65);
  CHECK(rep.sphere_solid_fraction > 0.55);
  CHECK(rep.core_solid_fraction ==
        Approx(rep.bulk_solid_fraction).margin(0.02));  // the core is bulk
  CHECK(rep.coordination_number > 10);
  CHECK(rep.coordination_number < 15);
}
