// Dynamics of bonded pairs and chains against analytic periods and wave speeds, for both
// integrators (one check, run per integrator).
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "engine_fixtures.hpp"
#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/engine.hpp"

using namespace fragkit::sim;
using fragkit::sim::test::chain;
using fragkit::sim::test::unbreakable_scene;

namespace {
constexpr double kR = 1e-4, kA = 2.2e-4;

// Mean period from the upward zero crossings of signal() (linear interpolation).
double measure_period(Engine& e, const std::function<double()>& signal, int crossings,
                      long max_steps) {
  std::vector<double> times;
  double prev = signal();
  for (long k = 0; k < max_steps && static_cast<int>(times.size()) < crossings + 1; ++k) {
    const double t0 = e.time();
    e.step();
    const double cur = signal();
    if (prev < 0 && cur >= 0) times.push_back(t0 + (e.time() - t0) * (-prev) / (cur - prev));
    prev = cur;
  }
  REQUIRE(static_cast<int>(times.size()) == crossings + 1);
  return (times.back() - times.front()) / crossings;
}

Integrator integrator_under_test() {
  return GENERATE(Integrator::velocity_verlet, Integrator::gear5);
}
}  // namespace

TEST_CASE("Integrator: axial period of a bonded pair is 2 pi sqrt(m / 2k)", "[sim][integrator]") {
  Scene sc = unbreakable_scene();
  sc.integration.integrator = integrator_under_test();
  sc.integration.safety = 0.05;
  Engine e(sc, chain(2, kA, kR));
  const double k = beam_stiffness(e.material(), kR, kR, kA).axial;
  const double m = e.state().mass[0];
  const double amp = 1e-4 * kA;
  e.mutable_state().x[1].x += amp;
  e.refresh();
  const double period = measure_period(
      e, [&] { return e.state().x[1].x - e.state().x[0].x - kA; }, 3, 100000);
  CHECK(period == Approx(2 * std::numbers::pi * std::sqrt(m / (2 * k))).epsilon(1e-3));
}

TEST_CASE("Integrator: torsional period of a bonded pair is 2 pi sqrt(J / (2 GJ/l))",
          "[sim][integrator]") {
  Scene sc = unbreakable_scene();
  sc.integration.integrator = integrator_under_test();
  sc.integration.safety = 0.05;
  Engine e(sc, chain(2, kA, kR));
  const double kt = beam_stiffness(e.material(), kR, kR, kA).twist;
  const double jp = e.state().inertia[0];
  // opposite twist rates about the axis: no net angular momentum
  e.mutable_state().w[1] = {1e-3 * std::sqrt(2 * kt / jp), 0, 0};
  e.mutable_state().w[0] = {-1e-3 * std::sqrt(2 * kt / jp), 0, 0};
  e.refresh();
  const double period = measure_period(
      e, [&] { return e.state().w[1].x; }, 3, 100000);
  CHECK(period == Approx(2 * std::numbers::pi * std::sqrt(jp / (2 * kt))).epsilon(1e-3));
}

TEST_CASE("Integrator: long-wave speed of a bonded chain is L sqrt(k/m)", "[sim][integrator]") {
  Scene sc = unbreakable_scene();
  sc.integration.integrator = integrator_under_test();
  sc.integration.safety = 0.1;
  const int n = 30;
  Engine e(sc, chain(n, kA, kR));
  const double k = beam_stiffness(e.material(), kR, kR, kA).axial;
  const double m = e.state().mass[0];
  // lowest axial mode of a free-free chain: u_j = cos(pi (j + 1/2) / n)
  ParticleState& s = e.mutable_state();
  for (int j = 0; j < n; ++j) s.x[j].x += 1e-5 * kA * std::cos(std::numbers::pi * (j + 0.5) / n);
  e.refresh();
  const double period = measure_period(
      e, [&] { return e.state().x[0].x; }, 2, 200000);
  // exact dispersion of the discrete chain, and the long-wave speed c = L sqrt(k/m)
  const double omega = 2 * std::sqrt(k / m) * std::sin(std::numbers::pi / (2 * n));
  CHECK(period == Approx(2 * std::numbers::pi / omega).epsilon(1e-4));
  const double c_measured = 2.0 * n * kA / period;  // wavelength 2 n L
  CHECK(c_measured == Approx(kA * std::sqrt(k / m)).epsilon(2e-3));
}
