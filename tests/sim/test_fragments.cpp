// Fragments (union-find over intact beams) and whole impacts of small lattice balls.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <numeric>

#include "engine_fixtures.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/fragments.hpp"
#include "fragkit/sim/simulation.hpp"

using namespace fragkit::sim;
using fragkit::sim::test::chain;
using fragkit::sim::test::lattice_ball;

namespace {
constexpr double kA = 2.2e-4;

Scene impact_scene(double v0) {
  Scene sc;
  sc.impact.velocity = v0;
  sc.integration.threads = 1;
  sc.integration.max_time = 2e-5;
  sc.integration.quiet_steps = 300;
  sc.output.progress = false;
  sc.output.time_series_interval = 2e-7;
  return sc;
}
Packing ball(std::uint64_t seed, double diameter = 9 * kA) {
  return lattice_ball(diameter, kA, 0.5 * kA, 0.03, seed);
}

double mass_sum(const fragkit::FragmentTable& t) {
  return std::accumulate(t.mass.begin(), t.mass.end(), 0.0);
}
}  // namespace

TEST_CASE("Fragments: components over intact beams, sorted by mass, masses add up",
          "[sim][fragments]") {
  Scene sc;
  Engine e(sc, chain(6, kA, 1e-4));
  BeamSet b = e.beams();
  b.intact[1] = 0;  // chain 0-1 | 2-3-4-5
  std::vector<std::int64_t> label;
  const auto t = fragment_table(e.state(), b, {0, 0, -1}, &label);
  REQUIRE(t.size() == 2);
  CHECK(t.n_particles[0] == 4);
  CHECK(t.n_particles[1] == 2);
  CHECK(label == std::vector<std::int64_t>{1, 1, 0, 0, 0, 0});
  CHECK(mass_sum(t) == Approx(e.state().total_mass()));
  CHECK(t.m0 == Approx(e.state().total_mass()));
  CHECK(t.detection_limit == Approx(e.state().mass[0]));
  CHECK(t.source == fragkit::Source::simulation);
  t.validate("test");
}

TEST_CASE("Fragments: phi is the angle of the fragment velocity to the impact direction",
          "[sim][fragments]") {
  Scene sc;
  Packing p = chain(2, kA, 1e-4);
  p.bonds.clear();
  Engine e(sc, p);
  e.mutable_state().v[0] = {0, 0, 3};   // bounced straight back: pi
  e.mutable_state().v[1] = {1, 0, -1};  // 45 degrees
  const auto t = fragment_table(e.state(), e.beams(), {0, 0, -1});
  REQUIRE(t.size() == 2);
  CHECK(t.phi[0] + t.phi[1] == Approx(std::numbers::pi + std::numbers::pi / 4));
}

TEST_CASE("Fragments: v0 = 1 m/s bounces without breaking: one fragment of the whole mass",
          "[sim][fragments]") {
  Scene sc = impact_scene(1.0);
  sc.integration.max_time = 2e-5;
  sc.integration.quiet_steps = 1000000000;  // run through the whole bounce
  const Packing p = ball(2, 6 * kA);
  const RunResult r = run_impact(sc, p);
  CHECK(r.summary.broken == 0);
  REQUIRE(r.fragments.size() == 1);
  CHECK(r.fragments.mass_rel[0] == Approx(1.0));
  CHECK(r.fragments.n_particles[0] == static_cast<std::int64_t>(p.size()));
  CHECK(r.summary.first_contact_time >= 0.0);
  CHECK(r.fragments.velocity[0][2] > 0.5);  // bounced back up
  CHECK(std::abs(r.summary.energy_error) < 1e-3);
  CHECK(r.series.size() > 10);
  CHECK(r.final_state.x.size() == p.size());
}

TEST_CASE("Fragments: v0 = 500 m/s shatters without NaN, masses add up to the sphere",
          "[sim][fragments]") {
  Scene sc = impact_scene(500.0);
  sc.integration.max_time = 1e-5;
  const Packing p = ball(3);
  const RunResult r = run_impact(sc, p);
  CHECK(r.summary.broken > 0);
  CHECK(r.fragments.size() > 10);
  CHECK(mass_sum(r.fragments) == Approx(r.fragments.m0).epsilon(1e-12));
  for (const auto& v : r.fragments.velocity) CHECK(std::isfinite(v[0] + v[1] + v[2]));
  CHECK(r.bond_log.size() == static_cast<std::size_t>(r.summary.broken));
  CHECK(std::abs(r.summary.energy_error) < 0.05);
  r.fragments.validate("test");
}

TEST_CASE("Fragments: the same seed gives the same result (disorder and healing on)",
          "[sim][fragments]") {
  Scene sc = impact_scene(150.0);
  sc.integration.max_time = 3e-6;
  sc.breaking.weibull_shape = 3.0;
  sc.breaking.disorder_seed = 42;
  sc.healing.healing_time = 0.0;
  const Packing p = ball(4, 7 * kA);
  const RunResult a = run_impact(sc, p), b = run_impact(sc, p);
  REQUIRE(a.summary.broken > 0);
  CHECK(a.summary.broken == b.summary.broken);
  CHECK(a.summary.healed == b.summary.healed);
  CHECK(a.fragments.mass == b.fragments.mass);
  CHECK(a.final_state.x == b.final_state.x);
  CHECK(a.bond_log.time == b.bond_log.time);
  sc.breaking.disorder_seed = 43;
  const RunResult c = run_impact(sc, p);
  CHECK(c.final_state.x != a.final_state.x);
}

TEST_CASE("Fragments: Weibull thresholds are reproducible with the Weibull mean",
          "[sim][fragments]") {
  Scene sc;
  Engine e(sc, chain(2001, kA, 1e-4));
  BeamSet b = e.beams();
  draw_weibull_thresholds(b, 0.02, 0.1, 3.0, 7);
  BeamSet c = e.beams();
  draw_weibull_thresholds(c, 0.02, 0.1, 3.0, 7);
  CHECK(b.threshold_strain == c.threshold_strain);
  const double mean =
      std::accumulate(b.threshold_strain.begin(), b.threshold_strain.end(), 0.0) / b.size();
  CHECK(mean == Approx(0.02 * std::tgamma(1.0 + 1.0 / 3.0)).epsilon(0.03));
}

TEST_CASE("Fragments: two threads give bit-identical runs", "[sim][fragments]") {
  Scene sc = impact_scene(200.0);
  sc.integration.threads = 2;
  sc.integration.max_time = 1e-7;
  const Packing p = ball(5, 6 * kA);
  const RunResult a = run_impact(sc, p), b = run_impact(sc, p);
  CHECK(a.summary.threads == 2);
  CHECK(a.final_state.x == b.final_state.x);
  CHECK(a.final_state.vz == b.final_state.vz);
  CHECK(a.series.beam_elastic == b.series.beam_elastic);
}

TEST_CASE("Fragments: Theta_th = 200 degrees breaks only by stretching, 1 degree mostly by bending",
          "[sim][fragments]") {
  Scene sc = impact_scene(300.0);
  sc.integration.max_time = 3e-6;
  const Packing p = ball(6, 7 * kA);
  sc.breaking.threshold_bending_deg = 200.0;  // tension limit of the paper
  const RunResult tension = run_impact(sc, p);
  REQUIRE(tension.summary.broken > 0);
  CHECK(tension.summary.broken_stretching == tension.summary.broken);
  sc.breaking.threshold_bending_deg = 1.0;  // bending limit
  const RunResult bending = run_impact(sc, p);
  CHECK(bending.summary.broken > tension.summary.broken);
  CHECK(bending.summary.broken_stretching < bending.summary.broken / 2);
}

TEST_CASE("Fragments: the status observer reports step, time, rate and counts",
          "[sim][fragments]") {
  Scene sc = impact_scene(300.0);
  sc.integration.max_time = 1e-6;
  const Packing p = ball(7, 6 * kA);
  RunObserver obs;
  obs.interval_seconds = 0.0;
  std::vector<RunStatus> seen;
  obs.on_status = [&](const RunStatus& s) { seen.push_back(s); };
  const RunResult r = run_impact(sc, p, &obs);
  REQUIRE(!seen.empty());
  CHECK(seen.back().step > 0);
  CHECK(seen.back().step <= r.summary.steps);
  CHECK(seen.back().time > 0.0);
  CHECK(seen.back().max_time == sc.integration.max_time);
  CHECK(seen.back().particle_steps_per_second > 0.0);
  CHECK(seen.back().broken <= r.summary.broken);
  CHECK(std::abs(seen.back().energy_error) < 0.05);
}

TEST_CASE("Fragments: the quiet-steps stop rule waits until the ball has left the wall",
          "[sim][fragments]") {
  // No beam can break (huge thresholds), so every step is quiet; the run must still go on
  // through the compression and the rebound and stop only once the ball is off the wall.
  Scene sc = impact_scene(5.0);
  sc.breaking.threshold_strain = 10.0;
  sc.breaking.threshold_bending_deg = 180.0;
  sc.integration.quiet_steps = 50;
  sc.integration.quiet_time = 1e-9;  // the window is the 50 steps
  const Packing p = ball(4, 6 * kA);
  const RunResult r = run_impact(sc, p);
  CHECK(r.summary.broken == 0);
  CHECK(r.summary.stop_reason == StopReason::quiet);
  REQUIRE(r.fragments.size() == 1);
  CHECK(r.fragments.velocity[0][2] > 0.0);  // moving away from the wall: the loading is over
  CHECK(r.summary.steps > 50 + 10);         // more than the quiet window after first contact
}
