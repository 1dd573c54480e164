// Engine work split over threads (engine.hpp: owner-computes ranges): the same loads and
// breaks as one thread, deterministic for a fixed thread count.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "engine_fixtures.hpp"
#include "fragkit/sim/contact.hpp"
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

TEST_CASE("Engine: 2 and 3 threads give the loads and breaks of 1 thread, to rounding",
          "[sim][engine]") {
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

TEST_CASE("Engine: healing over thousands of candidates (the parallel pass) heals as on 1 thread",
          "[sim][engine]") {
  // bending & healing with a tiny Theta_th: spinning particles break most beams, and the
  // pressed ones heal at once (t_h = 0); more than 4096 beams, so heal runs in parallel
  auto make = [](int threads) {
    Scene sc;
    sc.integration.threads = threads;
    sc.breaking.threshold_bending_deg = 0.05;
    sc.healing.healing_time = 0.0;
    Engine e(sc, lattice_ball(16 * kA, kA, 0.5 * kA, 0.03, 3, 0.5 * kA + 8.05 * kA));
    std::mt19937_64 rng(7);
    std::normal_distribution<double> g(0.0, 1.0);
    for (auto& w : e.mutable_state().w) w = {2e4 * g(rng), 2e4 * g(rng), 2e4 * g(rng)};
    e.refresh();
    return e;
  };
  Engine one = make(1), two = make(2);
  std::int64_t heals_seen = 0;
  for (int k = 0; k < 200; ++k) {
    one.step();
    two.step();
    heals_seen += static_cast<std::int64_t>(one.last_heals().size());
  }
  INFO("beams " << one.beams().size() << ", broken " << one.broken() << ", healed "
                << one.healed());
  REQUIRE(one.beams().size() > 4096);  // heal's parallel cut
  REQUIRE(one.broken() - one.healed() > 4096);
  REQUIRE(heals_seen > 1000);
  CHECK(two.broken() == one.broken());
  CHECK(two.healed() == one.healed());
  CHECK(max_diff(one.state().x, two.state().x) <= 1e-9 * kA);
}

TEST_CASE("Engine: the thread ranges follow the work (beams and pairs), not the particle count",
          "[sim][engine]") {
  // a ball whose lower-index half carries no beams: an equal split by particles would give
  // thread 1 nearly all the beam work
  Packing p = lattice_ball(8 * kA, kA, 0.5 * kA, 0.03, 3, 0.5 * kA + 4.05 * kA);
  const std::int32_t half = static_cast<std::int32_t>(p.size() / 2);
  decltype(p.bonds) kept;
  for (const auto& b : p.bonds)
    if (b.i >= half && b.j >= half) kept.push_back(b);
  p.bonds = kept;
  Scene sc;
  sc.integration.threads = 2;
  Engine e(sc, p);
  const auto& r = e.thread_ranges();
  REQUIRE(r.size() == 3);
  // the work of each range, counted as rebalance does (a listed pair 1, a beam 7, a pair
  // touching at the build 4 more)
  NeighbourList nl = [&] {
    double rsum = 0.0;
    for (double x : e.state().radius) rsum += x;
    NeighbourList l(sc.integration.neighbour_skin * rsum / static_cast<double>(e.state().size()));
    l.build(e.state());
    return l;
  }();
  std::vector<long> cost(e.state().size(), 0);
  for (std::size_t k = 0; k < e.beams().size(); ++k) cost[e.beams().i[k]] += 7;
  for (const std::int32_t i : nl.first()) cost[i] += 1;
  for (std::size_t i = 0; i < cost.size(); ++i) cost[i] += 4 * nl.touching(i);
  long w0 = 0, w1 = 0, most = 0;
  for (std::size_t i = 0; i < cost.size(); ++i) {
    (static_cast<std::int32_t>(i) < r[1] ? w0 : w1) += cost[i];
    most = std::max(most, cost[i]);
  }
  INFO("ranges 0, " << r[1] << ", " << r[2] << "; work " << w0 << " and " << w1);
  CHECK(r[1] > half);  // thread 0 takes the unbonded half and more
  CHECK(std::abs(w0 - w1) <= most);
}
