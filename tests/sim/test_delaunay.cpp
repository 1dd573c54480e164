// Delaunay bonds on configurations whose edges are known.
#include <catch2/catch.hpp>

#include "fragkit/error.hpp"
#include "fragkit/sim/delaunay_bonds.hpp"

using namespace fragkit::sim;

namespace {
bool has(const std::vector<BondPair>& b, int i, int j) {
  for (const auto& e : b)
    if (e.i == i && e.j == j) return true;
  return false;
}
}  // namespace

TEST_CASE("Delaunay: a tetrahedron with its centre has 10 edges", "[sim][delaunay]") {
  // Four tetrahedra around the centre: the 6 outer edges plus 4 spokes.
  const std::vector<Vec3> p = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}, {0, 0, 0}};
  const auto e = delaunay_edges(p);
  REQUIRE(e.size() == 10);
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j) CHECK(has(e, i, j));
  // spokes are sqrt(3) long, outer edges sqrt(8): with radius 1 (touching 2) and factor 1.0
  // only the spokes survive
  const std::vector<double> r(5, 1.0);
  const auto b = delaunay_bonds(p, r, 1.0);
  CHECK(b.size() == 4);
  for (int i = 0; i < 4; ++i) CHECK(has(b, i, 4));
}

TEST_CASE(
    "Delaunay: a cubic lattice bonded at 1.2 x touching keeps exactly the 3 n^2 (n-1) lattice "
    "edges",
    "[sim][delaunay]") {
  const int n = 4;
  std::vector<Vec3> p;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) p.push_back({double(x), double(y), double(z)});
  const std::vector<double> r(p.size(), 0.5);  // touching distance 1 = lattice spacing
  const auto b = delaunay_bonds(p, r, 1.2);
  CHECK(b.size() == static_cast<std::size_t>(3 * n * n * (n - 1)));
  for (const auto& e : b) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += (p[e.j][k] - p[e.i][k]) * (p[e.j][k] - p[e.i][k]);
    CHECK(d2 == Approx(1.0));
    CHECK(e.i < e.j);
  }
  // face diagonals (sqrt 2) appear with a larger factor
  CHECK(delaunay_bonds(p, r, 1.5).size() > b.size());
}

TEST_CASE("Delaunay: bonds to dropped particles vanish and survivors are renumbered",
          "[sim][delaunay]") {
  const std::vector<Vec3> p = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}, {0, 0, 0}};
  const std::vector<double> r(5, 1.0);
  const std::vector<std::int32_t> keep = {-1, 0, 1, 2, 3};  // drop particle 0, shift the rest
  const auto b = delaunay_bonds(p, r, 1.0, keep);
  REQUIRE(b.size() == 3);
  CHECK(has(b, 0, 3));
  CHECK(has(b, 1, 3));
  CHECK(has(b, 2, 3));
}

TEST_CASE("Delaunay: degenerate inputs and bad arguments", "[sim][delaunay]") {
  CHECK(delaunay_edges(std::vector<Vec3>{}).empty());
  CHECK(delaunay_edges(std::vector<Vec3>{{0, 0, 0}}).empty());
  CHECK(delaunay_edges(std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}}).size() == 1);
  const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}};
  const std::vector<double> r = {0.5, 0.5};
  CHECK_THROWS_WITH(delaunay_bonds(p, r, 0.0), Catch::Contains("bond_length_factor > 0"));
  const std::vector<double> r1 = {0.5};
  CHECK_THROWS_WITH(delaunay_bonds(p, r1, 1.5), Catch::Contains("2 centres, 1 radii"));
}

namespace {
// n x n x n simple cubic lattice of spacing 1, radii 0.5 / (1 + gap): every lattice edge has
// the gap l0 / (r_i + r_j) - 1 = gap, a face diagonal sqrt(2) (1 + gap) - 1.
struct Lattice {
  std::vector<Vec3> p;
  std::vector<double> r;
};
Lattice cubic_lattice(int n, double gap) {
  Lattice l;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) l.p.push_back({double(x), double(y), double(z)});
  l.r.assign(l.p.size(), 0.5 / (1 + gap));
  return l;
}
}  // namespace

TEST_CASE("Delaunay: touching bonds are the edges with gap below touching_gap, whatever the factor",
          "[sim][delaunay]") {
  const int n = 3;
  const Lattice l = cubic_lattice(n, 0.004);
  BondCriterion touching;
  touching.rule = BondingRule::touching;
  touching.touching_gap = 0.005;
  touching.bond_length_factor = 5.0;  // ignored by the touching rule
  const auto b = delaunay_bonds(l.p, l.r, touching);
  CHECK(b.size() == static_cast<std::size_t>(3 * n * n * (n - 1)));  // the 54 lattice edges
  touching.touching_gap = 0.004 * (1 - 1e-9);  // the gap itself is not below: none bonded
  CHECK(delaunay_bonds(l.p, l.r, touching).empty());
  touching.touching_gap = 0.5;  // face diagonals (gap 0.4199) join, body diagonals (0.739) not
  CHECK(delaunay_bonds(l.p, l.r, touching).size() ==
        static_cast<std::size_t>(3 * n * n * (n - 1) + 3 * n * (n - 1) * (n - 1)));
  // the delaunay rule reads the factor only, and the double overload is that rule
  BondCriterion delaunay;
  delaunay.bond_length_factor = 1.2;
  delaunay.touching_gap = 1e-9;  // ignored by the delaunay rule
  CHECK(delaunay_bonds(l.p, l.r, delaunay).size() == b.size());
  CHECK(delaunay_bonds(l.p, l.r, 1.2).size() == b.size());
}

TEST_CASE("Delaunay: the bonding criterion comes from the scene and names its key when bad",
          "[sim][delaunay]") {
  SampleParams s;
  CHECK(bond_criterion(s).rule == BondingRule::delaunay);
  CHECK(bond_criterion(s).describe() == "delaunay, l0 <= 1.5 (r_i + r_j)");
  s.bonding = BondingRule::touching;
  s.touching_gap = 0.01;
  const BondCriterion c = bond_criterion(s);
  CHECK(c.rule == BondingRule::touching);
  CHECK(c.touching_gap == 0.01);
  CHECK(c.describe() == "touching, gap l0/(r_i + r_j) - 1 < 0.01");
  // gap 0.0099 is bonded, 0.01 is not (strict)
  CHECK(c.bonds(2 * 1.0099, 2.0));
  CHECK_FALSE(c.bonds(2 * 1.0101, 2.0));
  BondCriterion bad = c;
  bad.touching_gap = 0;
  CHECK_THROWS_WITH(bad.check(), Catch::Contains("Scene::sample.touching_gap = 0") &&
                                     Catch::Contains("touching_gap > 0"));
  bad.bond_length_factor = -1;  // not read by the touching rule
  bad.touching_gap = 0.01;
  CHECK_NOTHROW(bad.check());
  bad.rule = BondingRule::delaunay;
  CHECK_THROWS_WITH(bad.check(), Catch::Contains("sample.bond_length_factor = -1"));
}
