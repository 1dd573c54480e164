// Checkpoint and restart: a run continued from a checkpoint is bit-identical to one that
// never stopped (both integrators, breaking, healing with t_h = 0, friction, disorder).
#include <catch2/catch.hpp>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "engine_fixtures.hpp"
#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/io/checkpoint.hpp"
#include "fragkit/sim/simulation.hpp"

using namespace fragkit::sim;
namespace fs = std::filesystem;

namespace {
constexpr double kA = 2.2e-4;
constexpr int kHalf = 400;  // steps before and after the checkpoint

fs::path tmp(const std::string& name) {
  fs::create_directories(FRAGKIT_TEST_TMP);
  return fs::path(FRAGKIT_TEST_TMP) / name;
}

// A ~200-particle ball hitting the wall hard enough to break and heal beams from the first
// steps on; two threads so the per-thread force buffers are exercised.
Engine impact_engine(Integrator integ, bool any_touching) {
  Scene sc;
  sc.integration.integrator = integ;
  sc.integration.threads = 2;
  sc.impact.velocity = 30.0;
  sc.healing.healing_time = 0.0;
  sc.healing.any_touching_pair = any_touching;
  sc.breaking.weibull_shape = 3.0;
  sc.breaking.disorder_seed = 11;
  sc.contact.friction_coefficient = 0.3;
  Engine e(sc, place_on_wall(test::lattice_ball(7 * kA, kA, 0.5 * kA, 0.03, 5)));
  for (auto& v : e.mutable_state().v) v = {0.0, 0.0, -sc.impact.velocity};
  e.refresh();
  return e;
}

// Index of the first entry where the columns differ bit for bit (== on doubles), -1 if none.
long first_diff(const std::vector<V3>& a, const std::vector<V3>& b) {
  if (a.size() != b.size()) return 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i].x == b[i].x && a[i].y == b[i].y && a[i].z == b[i].z)) return static_cast<long>(i);
  return -1;
}
long first_diff(const std::vector<Quat>& a, const std::vector<Quat>& b) {
  if (a.size() != b.size()) return 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i].w == b[i].w && a[i].x == b[i].x && a[i].y == b[i].y && a[i].z == b[i].z))
      return static_cast<long>(i);
  return -1;
}

void check_identical(const Engine& a, const Engine& b) {
  CHECK(a.step_count() == b.step_count());
  CHECK(a.time() == b.time());
  CHECK(first_diff(a.state().x, b.state().x) == -1);
  CHECK(first_diff(a.state().v, b.state().v) == -1);
  CHECK(first_diff(a.state().q, b.state().q) == -1);
  CHECK(first_diff(a.state().w, b.state().w) == -1);
  CHECK(first_diff(a.state().f, b.state().f) == -1);
  CHECK(a.beams().size() == b.beams().size());
  CHECK(a.beams().intact == b.beams().intact);
  CHECK(a.beams().rest_length == b.beams().rest_length);
  CHECK(a.beams().heal_count == b.beams().heal_count);
  CHECK(a.beams().pressed_time == b.beams().pressed_time);
  CHECK(a.broken() == b.broken());
  CHECK(a.broken_stretching() == b.broken_stretching());
  CHECK(a.healed() == b.healed());
  CHECK(a.dissipated() == b.dissipated());
  CHECK(a.broken_energy() == b.broken_energy());
  CHECK(a.neighbour_builds() == b.neighbour_builds());
  CHECK(a.energies().total() == b.energies().total());
}
}  // namespace

TEST_CASE("Checkpoint: a continued run is bit-identical to an uninterrupted one",
          "[sim][checkpoint]") {
  const Integrator integ = GENERATE(Integrator::velocity_verlet, Integrator::gear5);
  const bool any_touching = GENERATE(false, true);
  INFO((integ == Integrator::gear5 ? "gear5" : "velocity_verlet")
       << (any_touching ? ", any touching pair" : ""));

  Engine whole = impact_engine(integ, any_touching);
  for (int k = 0; k < 2 * kHalf; ++k) whole.step();

  Engine first = impact_engine(integ, any_touching);
  for (int k = 0; k < kHalf; ++k) first.step();
  // the checkpoint falls in the middle of the action: beams broke and healed before it and after it
  REQUIRE(first.broken() > 0);
  REQUIRE(first.healed() > 0);
  REQUIRE(whole.broken() > first.broken());
  REQUIRE(whole.healed() > first.healed());
  const fs::path file =
      tmp(std::string("checkpoint-") + (integ == Integrator::gear5 ? "gear" : "verlet") +
          (any_touching ? "-touch" : "") + ".h5");
  write_checkpoint(first, file);

  Engine resumed = read_checkpoint(file);
  CHECK(resumed.step_count() == kHalf);
  CHECK(resumed.time_step() == first.time_step());
  CHECK(resumed.threads() == first.threads());
  check_identical(first, resumed);  // the restored state is the saved one
  for (int k = 0; k < kHalf; ++k) resumed.step();
  check_identical(whole, resumed);

  for (int k = 0; k < kHalf; ++k) first.step();  // writing a checkpoint does not perturb the run
  check_identical(whole, first);
}

TEST_CASE("Checkpoint: bad checkpoint files are refused with the file and what is wrong",
          "[sim][checkpoint]") {
  SECTION("missing file") {
    const fs::path p = tmp("no-such-checkpoint.h5");
    fs::remove(p);
    CHECK_THROWS_WITH(read_checkpoint(p), Catch::Contains("no-such-checkpoint.h5") &&
                                              Catch::Contains("checkpoint") &&
                                              Catch::Contains("does not exist"));
  }
  SECTION("not an HDF5 file") {
    const fs::path p = tmp("checkpoint-text.h5");
    std::ofstream(p) << "step = 3\n";
    CHECK_THROWS_WITH(read_checkpoint(p),
                      Catch::Contains("checkpoint-text.h5") && Catch::Contains("not an HDF5 file"));
  }
  SECTION("an HDF5 file that is not a checkpoint") {
    const fs::path p = tmp("checkpoint-wrong.h5");
    {
      fragkit::H5Writer w(p);
      const std::vector<double> m{1.0, 2.0};
      w.write("fragments/mass", m);
    }
    CHECK_THROWS_WITH(read_checkpoint(p), Catch::Contains("checkpoint-wrong.h5") &&
                                              Catch::Contains("not a fragsim checkpoint") &&
                                              Catch::Contains("format = \"fragsim-checkpoint\""));
  }
  SECTION("a checkpoint with a column missing or of the wrong length") {
    Engine e = impact_engine(Integrator::velocity_verlet, false);
    const fs::path good = tmp("checkpoint-good.h5");
    write_checkpoint(e, good);
    const fragkit::H5Reader r(good);
    const std::vector<double> radius = r.read_doubles("checkpoint/engine/particles/radius");
    const std::vector<double> x = r.read_doubles("checkpoint/engine/particles/x");
    REQUIRE(x.size() == 3 * e.state().size());
    for (const bool drop : {true, false}) {
      const fs::path p = tmp(drop ? "checkpoint-no-x.h5" : "checkpoint-short-x.h5");
      {
        fragkit::H5Writer w(p);
        w.group("checkpoint");
        w.attribute("checkpoint", "format", std::string("fragsim-checkpoint"));
        w.attribute("checkpoint", "version", std::int64_t{1});
        w.write_string("checkpoint/scene", r.read_string("checkpoint/scene"));
        w.write("checkpoint/engine/particles/radius", radius);
        if (!drop)
          w.write("checkpoint/engine/particles/x", std::span<const double>(x.data(), x.size() - 3));
      }
      if (drop)
        CHECK_THROWS_WITH(read_checkpoint(p),
                          Catch::Contains("checkpoint-no-x.h5") &&
                              Catch::Contains("checkpoint/engine/particles/x is missing"));
      else
        CHECK_THROWS_WITH(read_checkpoint(p),
                          Catch::Contains("checkpoint-short-x.h5") &&
                              Catch::Contains("checkpoint/engine/particles/x has " +
                                              std::to_string(x.size() - 3) + " values, expected " +
                                              std::to_string(x.size())));
    }
  }
}

namespace {
// The run-level scene: the same ball, stopping at max_time with every output recorded.
Scene run_scene(Integrator integ) {
  Scene sc;
  sc.name = "checkpoint";
  sc.integration.integrator = integ;
  sc.integration.threads = 2;
  sc.integration.max_time = 1.5e-6;
  sc.integration.quiet_steps = 100000;
  sc.impact.velocity = 30.0;
  sc.healing.healing_time = 0.0;
  sc.breaking.weibull_shape = 3.0;
  sc.contact.friction_coefficient = 0.3;
  sc.output.progress = false;
  sc.output.time_series = true;
  sc.output.time_series_interval = 5e-8;
  sc.output.bond_log = true;
  sc.output.final_state = true;
  return sc;
}

// run_scene stopping by its quiet rule within max_time: a 0.2 us window
Scene stop_scene(QuietCounts counts) {
  Scene sc = run_scene(Integrator::velocity_verlet);
  sc.integration.max_time = 2e-5;
  sc.integration.quiet_steps = 100;
  sc.integration.quiet_time = 2e-7;
  sc.integration.quiet_counts = counts;
  return sc;
}

void check_same_run(const RunResult& a, const RunResult& b) {
  CHECK(a.summary.steps == b.summary.steps);
  CHECK(a.summary.simulated_time == b.summary.simulated_time);
  CHECK(a.summary.stop_reason == b.summary.stop_reason);
  CHECK(a.summary.first_contact_time == b.summary.first_contact_time);
  CHECK(a.summary.energy_input == b.summary.energy_input);
  CHECK(a.summary.energy_error == b.summary.energy_error);
  CHECK(a.summary.beams_initial == b.summary.beams_initial);
  CHECK(a.summary.broken == b.summary.broken);
  CHECK(a.summary.healed == b.summary.healed);
  CHECK(a.series.step == b.series.step);
  CHECK(a.series.time == b.series.time);
  CHECK(a.series.kinetic_translational == b.series.kinetic_translational);
  CHECK(a.series.beam_elastic == b.series.beam_elastic);
  CHECK(a.series.dissipated == b.series.dissipated);
  CHECK(a.series.broken == b.series.broken);
  CHECK(a.series.healed == b.series.healed);
  CHECK(a.series.wall_force == b.series.wall_force);
  CHECK(a.bond_log.step == b.bond_log.step);
  CHECK(a.bond_log.i == b.bond_log.i);
  CHECK(a.bond_log.j == b.bond_log.j);
  CHECK(a.bond_log.x == b.bond_log.x);
  CHECK(a.bond_log.kind == b.bond_log.kind);
  const FinalState &f = a.final_state, &g = b.final_state;
  CHECK(f.x == g.x);
  CHECK(f.y == g.y);
  CHECK(f.z == g.z);
  CHECK(f.vx == g.vx);
  CHECK(f.vz == g.vz);
  CHECK(f.qw == g.qw);
  CHECK(f.qx == g.qx);
  CHECK(f.wy == g.wy);
  CHECK(f.fragment == g.fragment);
  CHECK(f.beam_intact == g.beam_intact);
  CHECK(f.beam_heal_count == g.beam_heal_count);
  CHECK(a.fragments.mass == b.fragments.mass);
}

// Runs sc with its only checkpoint at `at` [s] (before the whole run's stop, after half of it),
// checks the run against `whole` and returns the checkpoint's path.
fs::path run_with_checkpoint(const Scene& sc, const Packing& packing, const RunResult& whole,
                             double at, const std::string& name) {
  RunControl control;
  control.checkpoint_path = tmp(name);
  control.checkpoint_every = at;  // the next multiple is after the stop
  REQUIRE(2 * at > whole.summary.simulated_time);
  fs::remove(control.checkpoint_path);
  const RunResult checkpointed = run_impact(sc, packing, nullptr, &control);
  check_same_run(whole, checkpointed);
  return control.checkpoint_path;
}

// Resumes the checkpoint at `path`: the same run as `whole`, stopped by the same quiet window.
void check_resumed_stop(const fs::path& path, const RunResult& whole) {
  const ResumedRun resumed = resume_run(path);
  check_same_run(whole, resumed.result);
  CHECK(resumed.result.summary.stop_reason == StopReason::quiet);
  CHECK(resumed.result.summary.quiet_window_steps == whole.summary.quiet_window_steps);
}
}  // namespace

TEST_CASE(
    "Checkpoint: run_impact checkpoints, and a resumed run ends exactly where the whole run ends",
    "[sim][checkpoint]") {
  const Integrator integ = GENERATE(Integrator::velocity_verlet, Integrator::gear5);
  const Scene sc = run_scene(integ);
  const Packing packing = test::lattice_ball(7 * kA, kA, 0.5 * kA, 0.03, 5);
  const RunResult whole = run_impact(sc, packing);
  REQUIRE(whole.summary.stop_reason == StopReason::max_time);
  REQUIRE(whole.summary.steps > 200);

  RunControl control;
  control.checkpoint_path = tmp(std::string("run-checkpoint-") +
                                (integ == Integrator::gear5 ? "gear" : "verlet") + ".h5");
  control.checkpoint_every = 0.4 * sc.integration.max_time;  // last one at 0.8 max_time
  fs::remove(control.checkpoint_path);
  const RunResult checkpointed = run_impact(sc, packing, nullptr, &control);
  check_same_run(whole, checkpointed);  // checkpoints do not perturb the run
  REQUIRE(fs::exists(control.checkpoint_path));

  const Restart rs = read_restart(control.checkpoint_path);
  REQUIRE(rs.progress.has_value());
  REQUIRE(rs.packing.has_value());
  CHECK(rs.packing->position == packing.position);
  CHECK(rs.engine.time() >= 0.8 * sc.integration.max_time);
  CHECK(rs.engine.time() < 0.8 * sc.integration.max_time + 2 * rs.engine.time_step());
  // events before and after the checkpoint, so the continued bond log and series are tested
  CHECK(rs.progress->bond_log.size() > 0);
  CHECK(whole.bond_log.size() > rs.progress->bond_log.size());
  CHECK(rs.progress->series.size() > 0);

  const ResumedRun resumed = resume_run(control.checkpoint_path);
  check_same_run(whole, resumed.result);
  CHECK(resumed.packing.radius == packing.radius);
  CHECK(resumed.scene.name == "checkpoint");
}

TEST_CASE("Checkpoint: an engine-only checkpoint cannot be resumed as a run", "[sim][checkpoint]") {
  const fs::path p = tmp("checkpoint-engine-only.h5");
  write_checkpoint(impact_engine(Integrator::velocity_verlet, false), p);
  CHECK_THROWS_WITH(resume_run(p), Catch::Contains("checkpoint-engine-only.h5") &&
                                       Catch::Contains("no /checkpoint/run and /packing"));
}

TEST_CASE("Checkpoint: a run resumed inside the stop window stops exactly where the whole run does",
          "[sim][checkpoint][stop]") {
  const Scene sc = stop_scene(QuietCounts::openings);  // undecided breaks in the state
  const Packing packing = test::lattice_ball(7 * kA, kA, 0.5 * kA, 0.03, 5);
  const RunResult whole = run_impact(sc, packing);
  REQUIRE(whole.summary.stop_reason == StopReason::quiet);
  const double t_stop = whole.summary.simulated_time, window = whole.summary.quiet_window_time;
  REQUIRE(whole.summary.first_contact_time >= 0.0);
  // one checkpoint in the step of a late break (undecided in the window's state), one in the
  // last window (counted steps in it); each the only one of its run
  const double dt = whole.summary.time_step;
  double t_break = -1.0;
  for (std::size_t k = 0; k < whole.bond_log.size(); ++k)
    if (whole.bond_log.kind[k] != static_cast<std::int8_t>(BondEventKind::healed))
      t_break = whole.bond_log.time[k];
  REQUIRE(t_break > 0.5 * t_stop);
  const double at[2] = {t_break - 0.5 * dt, t_stop - 0.5 * window};
  for (int k = 0; k < 2; ++k) {
    const fs::path path = run_with_checkpoint(sc, packing, whole, at[k],
                                              "run-checkpoint-stop-" + std::to_string(k) + ".h5");
    const Restart rs = read_restart(path);
    REQUIRE(rs.progress->stop.has_value());
    const QuietWindow::State& w = rs.progress->stop->window;
    if (k == 0) CHECK(!w.pending.empty());
    if (k == 1) CHECK(w.quiet > 0);
    check_resumed_stop(path, whole);
  }
}

TEST_CASE("Checkpoint: under quiet_counts = fragments a resumed run stops where the whole run does",
          "[sim][checkpoint][stop]") {
  Scene sc = stop_scene(QuietCounts::fragments);
  sc.integration.split_time = 5e-8;
  const Packing packing = test::lattice_ball(7 * kA, kA, 0.5 * kA, 0.03, 5);
  const RunResult whole = run_impact(sc, packing);
  REQUIRE(whole.summary.stop_reason == StopReason::quiet);
  REQUIRE(whole.summary.quiet_counts == "fragments");
  const double t_stop = whole.summary.simulated_time, window = whole.summary.quiet_window_time;
  const double dt = whole.summary.time_step;
  double t_event = -1.0;  // the last break or heal
  for (std::size_t k = 0; k < whole.bond_log.size(); ++k) t_event = whole.bond_log.time[k];
  REQUIRE(t_event > 0.5 * t_stop);
  // one checkpoint while the last event's split may still be pending, one in the last window
  const double at[2] = {t_event + 0.5 * sc.integration.split_time - 0.5 * dt,
                        t_stop - 0.5 * window};
  for (int k = 0; k < 2; ++k) {
    const fs::path path = run_with_checkpoint(
        sc, packing, whole, at[k], "run-checkpoint-fragments-" + std::to_string(k) + ".h5");
    const Restart rs = read_restart(path);
    REQUIRE(rs.progress->stop.has_value());
    CHECK(rs.progress->stop->partition.size() == packing.size());
    check_resumed_stop(path, whole);
  }
}
