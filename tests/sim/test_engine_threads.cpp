// Engine work split over threads (engine.hpp: owner-computes ranges): the same loads and
// breaks as one thread, deterministic for a fixed thread count.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine_fixtures.hpp"
#include "fragkit/sim/engine.hpp"

using namespace fragkit::sim;
using fragkit::sim::test::lattice_ball;

namespace {

constexpr double kA = 2.2e-4;  // lattice spacing [m]

// A lattice ball falling onto the wall with random spins, friction and damping on, real
// breaking thresholds: beams and contact pairs across the thread ranges all do work.
Engine falling_ball(int threads) {
  Scene sc;
  sc.integration.threads = threads;
  sc.contact.friction_coefficient = 0.5;
  sc.contact.tangential_damping = 1e4;
  sc.contact.normal_damping = 1e3;
  Engine e(sc, lattice_ball(8 * kA, kA, 0.5 * kA, 0.03, 3, 0.5 * kA + 4.05 * kA));
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& v : e.mutable_state().v) v = {0.5 * g(rng), 0.5 * g(rng), -80.0};
  for (auto& w : e.mutable_state().w) w = {2e3 * g(rng), 2e3 * g(rng), 2e3 * g(rng)};
  e.refresh();
  return e;
}

double max_abs(const std::vector<V3>& a) {
  double m = 0.0;
  for (const V3& v : a) m = std::max({m, std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  return m;
}

double max_diff(const std::vector<V3>& a, const std::vector<V3>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, norm(a[i] - b[i]));
  return m;
}

}  // namespace

TEST_CASE("Engine: 2 and 3 threads give the loads and breaks of 1 thread, to rounding", "[sim][engine]") {
  Engine one = falling_ball(1);
  const int threads = GENERATE(2, 3);
  Engine many = falling_ball(threads);
  REQUIRE(many.threads() == threads);
  // same loads at set-up: only the summation order differs
  CHECK(max_diff(one.state().f, many.state().f) <= 1e-12 * max_abs(one.state().f));
  CHECK(max_diff(one.state().m, many.state().m) <= 1e-12 * max_abs(one.state().m));
  // through the impact: the same beams break, the trajectories agree to rounding growth
  int steps = 0;
  for (; steps < 3000 && one.broken() < 50; ++steps) {
    one.step();
    many.step();
  }
  INFO("steps " << steps << ", dt " << one.time_step() << " s");
  REQUIRE(one.broken() >= 50);
  CHECK(many.broken() == one.broken());
  CHECK(many.touching_wall() == one.touching_wall());
  CHECK(max_diff(one.state().x, many.state().x) <= 1e-9 * kA);
  CHECK(many.energies().total() == Approx(one.energies().total()).epsilon(1e-9));
  CHECK(many.dissipated() == Approx(one.dissipated()).epsilon(1e-9));
}

TEST_CASE("Engine: a fixed thread count gives bit-identical runs", "[sim][engine]") {
  Engine a = falling_ball(2), b = falling_ball(2);
  for (int k = 0; k < 3000 && a.broken() < 50; ++k) {
    a.step();
    b.step();
  }
  REQUIRE(a.broken() >= 50);
  CHECK(a.broken() == b.broken());
  bool same = true;
  for (std::size_t i = 0; i < a.state().size(); ++i) {
    const V3 d = a.state().x[i] - b.state().x[i], w = a.state().w[i] - b.state().w[i];
    same = same && d.x == 0.0 && d.y == 0.0 && d.z == 0.0 && w.x == 0.0 && w.y == 0.0 && w.z == 0.0;
  }
  CHECK(same);
}
