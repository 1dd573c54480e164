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
