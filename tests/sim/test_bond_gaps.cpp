// Bond gaps l0/(r_i + r_j) - 1 and beams per particle on samples whose geometry is known.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/bond_gaps.hpp"
#include "fragkit/sim/delaunay_bonds.hpp"
#include "fragkit/sim/io/packing_file.hpp"
#include "fragkit/sim/packer.hpp"

using namespace fragkit::sim;

TEST_CASE("Bond gaps: a chain with gaps 0, 0.01, ..., 0.09 has the type-7 quantiles",
          "[sim][bond_gaps]") {
  // 11 particles of radius 0.5 on the x axis, bond k spans 1 + 0.01 k: gap 0.01 k.
  Packing p;
  double x = 0;
  for (int k = 0; k <= 10; ++k) {
    p.position.push_back({x, 0, 0});
    p.radius.push_back(0.5);
    x += 1 + 0.01 * k;
  }
  for (int k = 0; k < 10; ++k) p.bonds.push_back({k, k + 1});
  const BondGapStats s = bond_gap_stats(p);
  CHECK(s.bonds == 10);
  CHECK(s.min == Approx(0.0).margin(1e-15));
  // h = 9 p: q05 = 0.45 x 0.01, q25 = 2.25 x 0.01, median 4.5 x 0.01, ...
  CHECK(s.q05 == Approx(0.0045).margin(1e-14));
  CHECK(s.q25 == Approx(0.0225).margin(1e-14));
  CHECK(s.median == Approx(0.045).margin(1e-14));
  CHECK(s.q75 == Approx(0.0675).margin(1e-14));
  CHECK(s.q95 == Approx(0.0855).margin(1e-14));
  CHECK(s.max == Approx(0.09).margin(1e-14));
  CHECK(s.beams_per_particle == Approx(20.0 / 11.0));
  CHECK(s.beams_per_particle_min == 1);  // the chain's ends
  CHECK(s.beams_per_particle_max == 2);
  CHECK(s.particles_without_beam == 0);
  CHECK(s.unbonded_edges == -1);  // hand-made bonds: unknown
  const std::string r = bond_gap_report(s);
  CHECK(r.find("of 10 beams: min 0, 5% 0.0045, 25% 0.0225, median 0.045, 75% 0.0675, 95% "
               "0.0855, max 0.09") != std::string::npos);
  CHECK(r.find("beam count     1.8182 beams per particle (min 1, max 2); 0 without a beam") !=
        std::string::npos);
  CHECK(r.find("unbonded       unknown") != std::string::npos);
  // no bonds: zeros, every particle without a beam
  p.bonds.clear();
  const BondGapStats e = bond_gap_stats(p);
  CHECK(e.bonds == 0);
  CHECK(e.max == 0);
  CHECK(e.particles_without_beam == 11);
  p.bonds = {{0, 11}};
  CHECK_THROWS_WITH(bond_gap_stats(p), Catch::Contains("bond (0, 11)"));
}

TEST_CASE("Bond gaps: a 3 x 3 x 3 cubic lattice gives its 54 edges and 36 face diagonals exactly",
          "[sim][bond_gaps]") {
  // spacing 1, radii 0.5 / 1.002: lattice edges have gap 0.002, face diagonals
  // sqrt(2) 1.002 - 1 = 0.41704, body diagonals sqrt(3) 1.002 - 1 = 0.73552.
  Packing p;
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) p.position.push_back({double(x), double(y), double(z)});
  p.radius.assign(27, 0.5 / 1.002);
  const auto edges = static_cast<std::int64_t>(delaunay_edges(p.position).size());
  const double g1 = 0.002, g2 = std::sqrt(2.0) * 1.002 - 1;

  BondCriterion all;  // delaunay, 1.5: edges + face diagonals (every unit square gets one)
  p.bonds = delaunay_bonds(p.position, p.radius, all, {}, &p.unbonded_edges);
  BondGapStats s = bond_gap_stats(p);
  REQUIRE(s.bonds == 90);
  CHECK(p.unbonded_edges == edges - 90);  // the body diagonals of the triangulation
  // 54 gaps g1 then 36 gaps g2; h = 89 p: 4.45, 22.25, 44.5 fall on g1, 66.75 and 84.55 on g2
  CHECK(s.min == Approx(g1).epsilon(1e-12));
  CHECK(s.q05 == Approx(g1).epsilon(1e-12));
  CHECK(s.q25 == Approx(g1).epsilon(1e-12));
  CHECK(s.median == Approx(g1).epsilon(1e-12));
  CHECK(s.q75 == Approx(g2).epsilon(1e-12));
  CHECK(s.q95 == Approx(g2).epsilon(1e-12));
  CHECK(s.max == Approx(g2).epsilon(1e-12));
  CHECK(s.beams_per_particle == Approx(180.0 / 27.0));
  // which diagonal of a square CGAL picks is its choice: a corner has its 3 edges and 0 to 3
  // diagonals, the centre its 6 edges and up to 12
  CHECK(s.beams_per_particle_min >= 3);
  CHECK(s.beams_per_particle_max <= 18);

  BondCriterion touching;
  touching.rule = BondingRule::touching;
  p.bonds = delaunay_bonds(p.position, p.radius, touching, {}, &p.unbonded_edges);
  s = bond_gap_stats(p);
  REQUIRE(s.bonds == 54);
  CHECK(s.unbonded_edges == edges - 54);
  CHECK(s.min == Approx(g1).epsilon(1e-12));
  CHECK(s.max == Approx(g1).epsilon(1e-12));
  CHECK(s.beams_per_particle == Approx(108.0 / 27.0));
  CHECK(s.beams_per_particle_min == 3);
  CHECK(s.beams_per_particle_max == 6);
}

TEST_CASE("Bond gaps: the packer's Delaunay edges split into bonded and unbonded under both rules",
          "[sim][bond_gaps]") {
  SampleParams s;
  s.target_particles = 150;
  s.seed = 11;
  const Packing all = pack_sphere(s);
  s.bonding = BondingRule::touching;
  const Packing touching = pack_sphere(s);
  REQUIRE(all.unbonded_edges >= 0);
  REQUIRE(touching.unbonded_edges > all.unbonded_edges);
  // the same edges between kept particles, split differently
  CHECK(static_cast<std::int64_t>(all.bonds.size()) + all.unbonded_edges ==
        static_cast<std::int64_t>(touching.bonds.size()) + touching.unbonded_edges);
  const BondGapStats g = bond_gap_stats(touching);
  CHECK(g.max < s.touching_gap);
  CHECK(g.min >= 0);  // the packer leaves no overlap
  CHECK(g.beams_per_particle == Approx(touching.coordination_number()));
  CHECK(bond_gap_stats(all).max <= s.bond_length_factor - 1 + 1e-12);

  // the figures travel with the packing file
  const auto path = std::filesystem::path(FRAGKIT_TEST_TMP) / "bond_gaps_packing.h5";
  write_packing_hdf5(touching, path);
  const Packing back = read_packing_hdf5(path);
  CHECK(back.unbonded_edges == touching.unbonded_edges);
  const fragkit::H5Reader in(path);
  CHECK(in.attribute_double(kPackingGroup, "bond_gap_median").value_or(-1) == g.median);
  CHECK(in.attribute_double(kPackingGroup, "bond_gap_q95").value_or(-1) == g.q95);
  CHECK(in.attribute_int(kPackingGroup, "beams_per_particle_max").value_or(-1) ==
        g.beams_per_particle_max);
  CHECK(in.attribute_int(kPackingGroup, "unbonded_delaunay_edges").value_or(-1) ==
        touching.unbonded_edges);
}
