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
