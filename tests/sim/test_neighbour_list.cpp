// Neighbour list (contact.hpp): the parallel pair search gives the serial list (same pairs,
// same order) for any thread count, and the list holds exactly the pairs closer than
// r_i + r_j + skin (brute force).
#include <catch2/catch.hpp>
#include <cstdint>
#include <random>
#include <set>
#include <utility>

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

TEST_CASE("Neighbour list: exactly the pairs closer than r_i + r_j + skin, ascending i",
          "[sim][contact]") {
  const ParticleState s = cloud(1500, 8);
  const double skin = 2e-5;
  NeighbourList nl(skin);
  nl.build(s, 2);
  std::set<std::pair<std::int32_t, std::int32_t>> brute;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(s.size()); ++i)
    for (std::int32_t j = i + 1; j < static_cast<std::int32_t>(s.size()); ++j) {
      const double cut = s.radius[i] + s.radius[j] + skin;
      if (norm2(s.x[j] - s.x[i]) < cut * cut) brute.insert({i, j});
    }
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
