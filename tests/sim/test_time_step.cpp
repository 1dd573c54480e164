// The stable step of the state as it is (stable_time_step_now) and the engine's guard that
// stops a run whose contacts pressed deeper than its step allows.
#include <catch2/catch.hpp>
#include <cmath>

#include "engine_fixtures.hpp"
#include "fragkit/error.hpp"
#include "fragkit/sim/contact.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/time_step.hpp"

using namespace fragkit::sim;
using fragkit::sim::test::unbreakable_scene;

namespace {

constexpr double kR = 1e-4;  // particle radius [m]

// Two unbonded particles of radius kR, centres 2 kR - overlap apart along x, 1 m above the wall.
Packing pair_at(double overlap) {
  Packing p;
  p.position = {{0, 0, 1.0}, {2 * kR - overlap, 0, 1.0}};
  p.radius = {kR, kR};
  return p;
}

}  // namespace

TEST_CASE("Stable step now: a pressed pair and a sphere on the wall give 2/omega exactly",
          "[sim][time_step]") {
  const Scene sc = unbreakable_scene();
  const double xi = 1e-6;
  {
    const Engine e(sc, pair_at(xi));
    const ParticleState& s = e.state();
    const double k = hertz_stiffness(e.contact_law().e_star_pair, 0.5 * kR, xi);
    // two equal masses on a spring: omega^2 = k/(m/2)
    const double exact = 2.0 / std::sqrt(2.0 * k / s.mass[0]);
    const std::vector<std::int32_t> pair_i{0}, pair_j{1};
    const StableStep b =
        stable_time_step_now(s, e.beams(), e.material(), e.contact_law(), pair_i, pair_j);
    CHECK(b.bound == Approx(exact).epsilon(1e-12));
    CHECK(std::isinf(b.rotational));
  }
  {
    Packing p;
    p.position = {{0, 0, kR - xi}};  // pressed xi into the wall
    p.radius = {kR};
    const Engine e(sc, p);
    const double k = hertz_stiffness(e.contact_law().e_star_wall, kR, xi);
    const StableStep b =
        stable_time_step_now(e.state(), e.beams(), e.material(), e.contact_law(), {}, {});
    CHECK(b.bound == Approx(2.0 / std::sqrt(k / e.state().mass[0])).epsilon(1e-12));
  }
}

TEST_CASE("Stable step guard: contacts pressed deeper than the set-up bound stop the run, named",
          "[sim][time_step]") {
  Scene sc = unbreakable_scene();
  sc.impact.velocity = 1.0;  // the set-up bound assumes contacts of a 2 m/s impact
  const Engine probe(sc, pair_at(0.0));
  sc.integration.time_step = 0.9 * probe.stable_step().bound;
  Engine e(sc, pair_at(0.0));
  CHECK(e.stable_step_seen() >= e.time_step());
  // a slight press is within the bound
  e.mutable_state().x[1].x = 2 * kR - 1e-9;
  REQUIRE_NOTHROW(e.refresh());
  CHECK(e.stable_step_seen() >= e.time_step());
  // a particle and its 12 close-packed neighbours, all pressed by a quarter radius: far
  // stiffer than the 2 m/s impact of 12 neighbours the set-up bound assumed
  Packing cluster;
  cluster.position = {{0, 0, 1.0}};
  const double d = (2 * kR - kR / 4) / std::sqrt(2.0);
  for (int a = 0; a < 3; ++a)
    for (const double u : {-d, d})
      for (const double v : {-d, d}) {
        double c[3] = {0, 0, 0};
        c[a] = u, c[(a + 1) % 3] = v;
        cluster.position.push_back({c[0], c[1], 1.0 + c[2]});
      }
  cluster.radius.assign(cluster.position.size(), kR);
  CHECK_THROWS_WITH(Engine(sc, cluster), Catch::Contains("exceeds the stable bound") &&
                                             Catch::Contains("integration.safety") &&
                                             Catch::Contains("integration.time_step"));
  // set_time_step is the tests' way around every check: no guard then
  sc.integration.time_step.reset();
  sc.integration.safety = 0.01;  // safe for the cluster
  Engine free(sc, cluster);
  free.set_time_step(0.9 * probe.stable_step().bound);
  CHECK_NOTHROW(free.refresh());
}
