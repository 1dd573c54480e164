// Energy conservation of both integrators, the automatic time step, the refusal of an
// unstable requested step and the blow-up guard.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <random>

#include "engine_fixtures.hpp"
#include "fragkit/error.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/simulation.hpp"

using namespace fragkit::sim;
using fragkit::sim::test::lattice_ball;
using fragkit::sim::test::unbreakable_scene;

namespace {
constexpr double kA = 2.2e-4;

// A ball with random thermal velocities and spins (no net momentum needed), beams and
// Hertz contacts active (r = 0.48 a with jitter gives overlaps).
Engine thermal_ball(const Scene& sc, std::uint64_t seed) {
  Engine e(sc, lattice_ball(6 * kA, kA, 0.48 * kA, 0.05, seed, 1e-2));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  ParticleState& s = e.mutable_state();
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.v[i] = 0.5 * V3{g(rng), g(rng), g(rng)};
    s.w[i] = (0.5 / s.radius[i]) * V3{g(rng), g(rng), g(rng)};
  }
  e.refresh();
  return e;
}

double max_relative_drift(Engine& e, int steps) {
  const double e0 = e.energies().total();
  double worst = 0.0;
  for (int k = 1; k <= steps; ++k) {
    e.step();
    if (k % 20 == 0) worst = std::max(worst, std::abs(e.energies().total() - e0) / e0);
  }
  return worst;
}
}  // namespace

TEST_CASE("Energy: conserved without damping or breaking (Verlet error 7e-5, Gear 8e-6 measured)",
          "[sim][energy]") {
  const Integrator integ = GENERATE(Integrator::velocity_verlet, Integrator::gear5);
  Scene sc = unbreakable_scene();
  sc.integration.integrator = integ;
  Engine e = thermal_ball(sc, 21);
  REQUIRE(e.contact_pairs() > 0);
  const double drift = max_relative_drift(e, 2000);
  std::printf("energy drift over 2000 steps at dt = 0.2 x bound, %s: %.3g\n",
              integ == Integrator::gear5 ? "gear5" : "velocity_verlet", drift);
  CHECK(drift < (integ == Integrator::gear5 ? 2e-5 : 1.5e-4));
  CHECK(e.broken() == 0);
}

TEST_CASE("Energy: 1000x stiffer beams shrink the automatic step ~sqrt(1000)x and stay stable",
          "[sim][energy]") {
  Scene sc = unbreakable_scene();
  Engine soft = thermal_ball(sc, 5);
  sc.beam.youngs_modulus *= 1000;
  sc.beam.shear_modulus *= 1000;
  Engine stiff = thermal_ball(sc, 5);
  const double ratio = soft.time_step() / stiff.time_step();
  CHECK(ratio > 0.5 * std::sqrt(1000.0));
  CHECK(ratio < 1.05 * std::sqrt(1000.0));
  CHECK(max_relative_drift(stiff, 1000) < 1e-4);
}

TEST_CASE("Energy: a requested time step of 2x the stable bound is refused, naming the bound",
          "[sim][energy]") {
  Scene sc = unbreakable_scene();
  const Packing p = lattice_ball(6 * kA, kA, 0.48 * kA, 0.05, 3, 1e-2);
  const double bound = Engine(sc, p).stable_step().bound;
  sc.integration.time_step = 2 * bound;
  try {
    Engine e(sc, p);
    FAIL("time step above the bound accepted");
  } catch (const fragkit::Error& err) {
    CHECK(err.kind() == fragkit::Error::Kind::parameter);
    const std::string msg = err.what();
    CHECK_THAT(msg, Catch::Contains("IntegrationParams::time_step"));
    CHECK_THAT(msg, Catch::Contains("stable bound"));
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", bound);
    CHECK_THAT(msg, Catch::Contains(b));
  }
  sc.integration.time_step = 0.9 * bound;  // below the bound: accepted as given
  CHECK(Engine(sc, p).time_step() == 0.9 * bound);
}

TEST_CASE("Energy: a forced unstable step trips the blow-up guard with step, particle and quantity",
          "[sim][energy]") {
  Scene sc = unbreakable_scene();
  sc.integration.max_time = 1.0;
  sc.output.progress = false;
  Engine e = thermal_ball(sc, 9);
  e.set_time_step(3.0 * e.stable_step().bound);
  try {
    run_engine(e);
    FAIL("unstable run finished");
  } catch (const fragkit::Error& err) {
    CHECK(err.kind() == fragkit::Error::Kind::numerical);
    const std::string msg = err.what();
    CHECK_THAT(msg, Catch::Contains("blow-up at step"));
    CHECK_THAT(msg, Catch::Contains("particle"));
    CHECK((msg.find("energy") != std::string::npos || msg.find("non-finite") != std::string::npos));
  }
}

TEST_CASE("Energy: a non-finite velocity is reported with its step and particle", "[sim][energy]") {
  Scene sc = unbreakable_scene();
  Engine e = thermal_ball(sc, 9);
  e.mutable_state().v[7].y = std::nan("");
  try {
    e.step();
    FAIL("NaN not detected");
  } catch (const fragkit::Error& err) {
    const std::string msg = err.what();
    CHECK_THAT(msg, Catch::Contains("step 1"));
    CHECK_THAT(msg, Catch::Contains("particle 7"));
    CHECK_THAT(msg, Catch::Contains("non-finite"));
  }
}
