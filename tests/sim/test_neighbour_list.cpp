// Neighbour list (contact.hpp): the parallel pair search gives the serial list (same pairs,
// same order) for any thread count, the list holds exactly the pairs closer than
// r_i + r_j + skin, and the per-particle margins keep every unlisted pair apart (brute force).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "fragkit/sim/contact.hpp"
#include "fragkit/sim/state.hpp"

using namespace fragkit::sim;

namespace {

// n particles of radius ~r scattered in a box of edge L (dense enough for ~6 pairs each)
ParticleState cloud(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = 1e-4, L = r * std::cbrt(n * 9.0);
  ParticleState s;
  for (int k = 0; k < n; ++k)
    s.add({L * u(rng), L * u(rng), L * u(rng)}, r * (0.8 + 0.4 * u(rng)), 2500.0);
  return s;
}

}  // namespace

TEST_CASE("Neighbour list: 2, 3 and 5 threads build the 1-thread list, pair for pair",
          "[sim][contact]") {
  const ParticleState s = cloud(5000, 3);
  NeighbourList one(2e-5);
  one.build(s, 1);
  REQUIRE(one.size() > 5000);
  const int threads = GENERATE(2, 3, 5);
  NeighbourList many(2e-5);
  many.build(s, threads);
  many.build(s, threads);  // reused buffers give the same list again
  INFO(threads << " threads");
  CHECK(many.first() == one.first());
  CHECK(many.second() == one.second());
}

TEST_CASE(
    "Neighbour list: exactly the pairs closer than r_i + r_j + skin, ascending i, with touching "
    "counts",
    "[sim][contact]") {
  const ParticleState s = cloud(1500, 8);
  const double skin = 2e-5;
  NeighbourList nl(skin);
  nl.build(s, 2);
  std::set<std::pair<std::int32_t, std::int32_t>> brute;
  std::vector<std::int32_t> touching(s.size(), 0);  // pairs (i, j > i) with d < r_i + r_j
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(s.size()); ++i)
    for (std::int32_t j = i + 1; j < static_cast<std::int32_t>(s.size()); ++j) {
      const double cut = s.radius[i] + s.radius[j] + skin, rr = s.radius[i] + s.radius[j];
      if (norm2(s.x[j] - s.x[i]) < cut * cut) brute.insert({i, j});
      if (norm2(s.x[j] - s.x[i]) < rr * rr) ++touching[i];
    }
  std::int64_t touching_pairs = 0, touching_wrong = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    touching_pairs += touching[i];
    touching_wrong += nl.touching(i) != touching[i];
  }
  CHECK(touching_pairs > 100);
  CHECK(touching_wrong == 0);
  std::set<std::pair<std::int32_t, std::int32_t>> listed;
  bool ascending = true;
  for (std::size_t p = 0; p < nl.size(); ++p) {
    listed.insert({nl.first()[p], nl.second()[p]});
    if (p > 0 && nl.first()[p] < nl.first()[p - 1]) ascending = false;
  }
  CHECK(listed.size() == nl.size());  // no duplicates
  CHECK(listed == brute);
  CHECK(ascending);
}

TEST_CASE("Neighbour list: a dense core with debris spread 10^4 times wider, exact and fine-celled",
          "[sim][contact]") {
  // the grid keeps its cell edge 2 r_max + skin however far the debris flew: occupied cells
  // only are stored (a dense grid over this box would hold ~10^13 cells)
  ParticleState s = cloud(3000, 5);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 1e-4, wide = 1.0;  // [m]
  for (int k = 0; k < 300; ++k) {     // debris in close pairs: they must still be listed
    const V3 c{wide * u(rng), wide * u(rng), 0.5 * wide * u(rng)};
    s.add(c, r, 2500.0);
    s.add(c + V3{1.5 * r * u(rng), 1.5 * r * u(rng), 1.5 * r * u(rng)}, r, 2500.0);
  }
  const double skin = 2e-5;
  NeighbourList nl(skin);
  nl.build(s, 2);
  std::set<std::pair<std::int32_t, std::int32_t>> brute, listed;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(s.size()); ++i)
    for (std::int32_t j = i + 1; j < static_cast<std::int32_t>(s.size()); ++j) {
      const double cut = s.radius[i] + s.radius[j] + skin;
      if (norm2(s.x[j] - s.x[i]) < cut * cut) brute.insert({i, j});
    }
  for (std::size_t p = 0; p < nl.size(); ++p) listed.insert({nl.first()[p], nl.second()[p]});
  CHECK(listed == brute);
  CHECK(listed.size() == nl.size());
  // the grid costs memory per particle, not per cell of the box
  CHECK(nl.memory_bytes() < 400 * s.size());
  NeighbourList one(skin);
  one.build(s, 1);
  CHECK(one.first() == nl.first());
  CHECK(one.second() == nl.second());
}

TEST_CASE("Neighbour list: margins m_i >= skin/2 with m_i + m_j <= the gap of every unlisted pair",
          "[sim][contact]") {
  // the validity rule of the list (contact.hpp): checked on all pairs by brute force, on a
  // dense cloud with lone debris, some in close pairs (listed) and some alone
  ParticleState s = cloud(1200, 4);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 1e-4, wide = 0.05;  // [m]
  for (int k = 0; k < 60; ++k) {
    const V3 c{wide * u(rng), wide * u(rng), 0.5 * wide * u(rng)};
    s.add(c, r * (1.0 + 0.2 * u(rng)), 2500.0);
    if (k % 2 == 0) s.add(c + V3{2.2 * r, 0.0, 0.0}, r, 2500.0);  // a listed partner
  }
  const double skin = 2e-5;
  for (int k = 0; k < 100; ++k) {  // lone pairs 1 to 4 cell edges apart: the outer cells count
    const V3 c{wide * u(rng), wide * u(rng), 0.5 * wide * u(rng)};
    const V3 dir{u(rng), u(rng), u(rng)};
    const double d = (2.0 * 1.2 * r + skin) * (2.5 + 1.5 * u(rng));
    s.add(c, r, 2500.0);
    s.add(c + (d / norm(dir)) * dir, r, 2500.0);
  }
  NeighbourList nl(skin);
  nl.build(s, 2);
  std::set<std::pair<std::int32_t, std::int32_t>> listed;
  for (std::size_t p = 0; p < nl.size(); ++p) listed.insert({nl.first()[p], nl.second()[p]});
  const std::int32_t n = static_cast<std::int32_t>(s.size());
  double rmax = 0.0;
  for (double ri : s.radius) rmax = std::max(rmax, ri);
  int violations = 0, below_half_skin = 0, lone = 0, lone_short = 0;
  for (std::int32_t i = 0; i < n; ++i) {
    below_half_skin += nl.margin(i) < 0.5 * skin;
    double nearest_unlisted = 1e300;
    for (std::int32_t j = 0; j < n; ++j) {
      if (j == i || listed.count({std::min(i, j), std::max(i, j)})) continue;
      const double gap = norm(s.x[j] - s.x[i]) - s.radius[i] - s.radius[j];
      nearest_unlisted = std::min(nearest_unlisted, gap);
      violations += j > i && nl.margin(i) + nl.margin(j) > gap;
    }
    // nothing unlisted within the 5 x 5 x 5 cells (edge h = 2 r_max + skin; all within
    // 3 sqrt(3) h): the margin is at least half of 2h - r_i - r_max
    const double h = 2.0 * rmax + skin;
    if (nearest_unlisted > 6.0 * h) {
      ++lone;
      lone_short += nl.margin(i) < (1.0 - 1e-8) * 0.5 * (2.0 * h - s.radius[i] - rmax);
    }
  }
  CHECK(violations == 0);
  CHECK(below_half_skin == 0);
  CHECK(lone > 30);
  CHECK(lone_short == 0);
  // the same margins for any thread count
  NeighbourList one(skin);
  one.build(s, 1);
  int differ = 0;
  for (std::int32_t i = 0; i < n; ++i) differ += one.margin(i) != nl.margin(i);
  CHECK(differ == 0);
}

TEST_CASE("Neighbour list: restore rebuilds the saved list and rejects pairs it does not give",
          "[sim][contact]") {
  const ParticleState s = cloud(800, 9);
  NeighbourList a(2e-5);
  a.build(s, 1);
  a.build(s, 1);
  NeighbourList b(2e-5);
  b.restore(a.first(), a.second(), a.reference_positions(), a.builds(), s.radius);
  CHECK(b.first() == a.first());
  CHECK(b.second() == a.second());
  CHECK(b.builds() == 2);
  int differ = 0;
  for (std::size_t i = 0; i < s.size(); ++i) differ += b.margin(i) != a.margin(i);
  CHECK(differ == 0);
  std::vector<std::int32_t> fewer = a.second();
  fewer.pop_back();
  NeighbourList c(2e-5);
  CHECK_THROWS_WITH(c.restore(a.first(), fewer, a.reference_positions(), 2, s.radius),
                    Catch::Contains("not those of the saved reference positions"));
}
