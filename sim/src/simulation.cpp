// The run loop: steps, stop rule, time series, bond log, status reports, energy guard,
// fragments at the end.
#include "fragkit/sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "fragkit/error.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/fragments.hpp"
#include "fragkit/sim/io/checkpoint.hpp"
#include "fragkit/sim/io/snapshot_xdmf.hpp"
#include "fragkit/sim/sample_density.hpp"
#include "fragkit/sim/stop_rule.hpp"

namespace fragkit::sim {
namespace {

constexpr double kEnergyTolerance = 0.05;  // allowed relative excess over the input energy

std::string format_g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void record_sample(const Engine& e, const Energies& en, TimeSeries& ts) {
  ts.step.push_back(e.step_count());
  ts.time.push_back(e.time());
  ts.kinetic_translational.push_back(en.kinetic_translational);
  ts.kinetic_rotational.push_back(en.kinetic_rotational);
  ts.beam_elastic.push_back(en.beam_elastic);
  ts.contact_elastic.push_back(en.contact_elastic);
  ts.dissipated.push_back(e.dissipated());
  ts.broken_beam_energy.push_back(e.broken_energy());
  ts.broken.push_back(e.broken());
  ts.healed.push_back(e.healed());
  ts.wall_force.push_back(e.wall_force());
}

void log_events(const Engine& e, BondLog& log) {
  const ParticleState& s = e.state();
  const BeamSet& b = e.beams();
  auto add = [&](std::int32_t k, BondEventKind kind) {
    const V3 mid = 0.5 * (s.x[b.i[k]] + s.x[b.j[k]]);
    log.time.push_back(e.time());
    log.step.push_back(e.step_count());
    log.i.push_back(b.i[k]);
    log.j.push_back(b.j[k]);
    log.x.push_back(mid.x);
    log.y.push_back(mid.y);
    log.z.push_back(mid.z);
    log.kind.push_back(static_cast<std::int8_t>(kind));
  };
  for (const BreakRecord& r : e.last_breaks())
    add(r.beam, r.mode == BreakMode::stretching ? BondEventKind::broken_stretching
                                                : BondEventKind::broken_bending);
  for (std::int32_t k : e.last_heals()) add(k, BondEventKind::healed);
}

// Fills the reused snapshot buffer from the engine's state and hands it to the sink.
void take_snapshot(const Engine& e, Snapshot& snap, const SnapshotSink& sink) {
  const ParticleState& s = e.state();
  const BeamSet& b = e.beams();
  const std::size_t n = s.size(), m = b.size();
  snap.step = e.step_count();
  snap.time = e.time();
  snap.position.resize(3 * n);
  snap.velocity.resize(3 * n);
  snap.radius.assign(s.radius.begin(), s.radius.end());
  for (std::size_t i = 0; i < n; ++i) {
    snap.position[3 * i] = s.x[i].x, snap.position[3 * i + 1] = s.x[i].y,
                      snap.position[3 * i + 2] = s.x[i].z;
    snap.velocity[3 * i] = s.v[i].x, snap.velocity[3 * i + 1] = s.v[i].y,
                      snap.velocity[3 * i + 2] = s.v[i].z;
  }
  std::size_t count = 0;
  snap.fragment = label_fragments(s, b, &count);
  snap.fragments = static_cast<std::int64_t>(count);
  snap.beam_pairs.resize(2 * m);
  snap.beam_state.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    snap.beam_pairs[2 * k] = b.i[k], snap.beam_pairs[2 * k + 1] = b.j[k];
    const bool healed = k < b.heal_count.size() && b.heal_count[k] > 0;
    snap.beam_state[k] = static_cast<std::uint8_t>(
        !b.intact[k] ? BeamState::broken : (healed ? BeamState::healed : BeamState::intact));
  }
  sink(snap);
  ++snap.index;
}

double energy_error(const Engine& e, const Energies& en, double e0) {
  const double now = en.total() + e.dissipated() + e.broken_energy();
  return e0 > 0.0 ? (now - e0) / e0 : now;
}

// Blow-up guard: energy may only leave the system (damping, breaking).
void energy_guard(const Engine& e, const Energies& en, double e0) {
  const double now = en.total() + e.dissipated() + e.broken_energy();
  if (std::isfinite(now) && now <= (1.0 + kEnergyTolerance) * e0 + 1e-30) return;
  const ParticleState& s = e.state();
  std::size_t worst = 0;
  double worst_ke = -1.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double ke = 0.5 * s.mass[i] * norm2(s.v[i]) + 0.5 * s.inertia[i] * norm2(s.w[i]);
    if (!(ke <= worst_ke)) {
      worst_ke = ke;
      worst = i;
      if (!std::isfinite(ke)) break;
    }
  }
  throw Error::numerical(
      "fragsim", "blow-up at step " + std::to_string(e.step_count()) +
                     " (t = " + format_g(e.time()) + " s): total energy " + format_g(now) +
                     " J exceeds the input " + format_g(e0) + " J by more than " +
                     format_g(100 * kEnergyTolerance) + " %; particle " + std::to_string(worst) +
                     " has the largest kinetic energy " + format_g(worst_ke) + " J (speed " +
                     format_g(norm(s.v[worst])) + " m/s); time step " + format_g(e.time_step()) +
                     " s, stable bound " + format_g(e.stable_step().bound) + " s");
}

}  // namespace

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::quiet:
      return "quiet";
    case StopReason::max_time:
      return "max_time";
  }
  return "unknown";
}

const char* to_string(QuietCounts c) {
  switch (c) {
    case QuietCounts::openings:
      return "openings";
    case QuietCounts::breaks:
      return "breaks";
    case QuietCounts::breaks_and_heals:
      return "breaks_and_heals";
    case QuietCounts::fragments:
      return "fragments";
  }
  return "unknown";
}

Packing place_on_wall(const Packing& packing) {
  Packing p = packing;
  double w = 0.0, cx = 0.0, cy = 0.0, zmin = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i], wi = r * r * r;
    w += wi;
    cx += wi * p.position[i][0];
    cy += wi * p.position[i][1];
    zmin = std::min(zmin, p.position[i][2] - r);
  }
  if (w > 0) {
    cx /= w;
    cy /= w;
  }
  for (auto& x : p.position) {
    x[0] -= cx;
    x[1] -= cy;
    x[2] -= zmin;
  }
  return p;
}

RunResult run_impact(const Scene& scene, const Packing& packing, const RunObserver* observer,
                     const RunControl* control) {
  Engine engine(scene, place_on_wall(packing));
  for (auto& v : engine.mutable_state().v) v = {0.0, 0.0, -scene.impact.velocity};
  engine.refresh();
  RunControl c = control ? *control : RunControl{};
  c.packing = &packing;  // the sample as packed: the bulk sphere's diameter (RunSummary)
  return run_engine(engine, observer, &c);
}

namespace {

// The summary fields known before the first step: step sizes, counts, sample mass and density.
RunSummary start_summary(const Engine& e, const RunControl* control, const RunProgress* resume) {
  const Scene& sc = e.scene();
  const IntegrationParams& ip = sc.integration;
  RunSummary sum;
  sum.time_step = e.time_step();
  sum.stable_time_step = e.stable_step().bound;
  sum.beams_initial = resume ? resume->beams_initial : static_cast<std::int64_t>(e.beams().size());
  sum.particles = static_cast<std::int64_t>(e.state().size());
  sum.threads = e.threads();
  sum.integrator = ip.integrator == Integrator::gear5 ? "gear5" : "velocity_verlet";
  const ParticleState& s = e.state();
  for (std::size_t i = 0; i < s.size(); ++i) sum.sample_mass += s.mass[i];
  Packing from_state;  // positions and radii only, when the run was not given its packing
  if (!control || !control->packing)
    for (std::size_t i = 0; i < s.size(); ++i) {
      from_state.position.push_back({s.x[i].x, s.x[i].y, s.x[i].z});
      from_state.radius.push_back(s.radius[i]);
    }
  const Packing& sphere = control && control->packing ? *control->packing : from_state;
  sum.density_kind = sc.sample.density_kind == DensityKind::bulk ? "bulk" : "particle";
  sum.particle_density = particle_density(sc.sample, sphere);
  sum.bulk_diameter = bulk_sphere_diameter(sc.sample, sphere);
  sum.bulk_density = sum.sample_mass / (std::numbers::pi / 6.0 * std::pow(sum.bulk_diameter, 3));
  return sum;
}

// Snapshot steps (0: none); refuses snapshots with checkpoints, a restart or no sink.
std::int64_t snapshot_every(const Scene& sc, double dt, const RunControl* control, bool checkpoints,
                            bool resume) {
  const OutputParams& out = sc.output;
  if (!out.snapshots) return 0;
  if (checkpoints || resume)
    throw Error::parameter(
        "Scene", "output.snapshots", "true",
        "false with checkpoints or a restart (snapshots are written into the run file as they "
        "are taken; those of an interrupted run cannot be continued)");
  if (!control || !control->snapshot_sink)
    throw Error::parameter(
        "Scene", "output.snapshots", "true",
        "a snapshot sink to write them to (RunControl::snapshot_sink; fragsim run writes them "
        "into the run file)");
  return std::max<std::int64_t>(1, std::llround(out.snapshot_interval / dt));
}

// The run loop's state for a checkpoint.
RunProgress progress_of(const RunResult& res, const StopRule& stop, std::int64_t steps,
                        double wall_time) {
  RunProgress p;
  p.series = res.series;
  p.bond_log = res.bond_log;
  p.energy_input = res.summary.energy_input;
  p.first_contact_time = res.summary.first_contact_time;
  p.quiet = stop.window().quiet();
  p.stop = stop.state();
  p.steps = steps;
  p.beams_initial = res.summary.beams_initial;
  p.wall_time = wall_time;
  return p;
}

// A status report: elapsed [s] and done (this session's steps) give the rates.
RunStatus status_of(const Engine& e, const StopRule& stop, double e0, double elapsed, double done) {
  const IntegrationParams& ip = e.scene().integration;
  const double n = static_cast<double>(e.state().size());
  RunStatus st;
  st.step = e.step_count();
  st.time = e.time();
  st.max_time = ip.max_time;
  st.particle_steps_per_second = elapsed > 0 ? n * done / elapsed : 0.0;
  st.estimated_seconds_left = (ip.max_time - e.time()) / e.time_step() * elapsed / done;
  st.broken = e.broken();
  st.healed = e.healed();
  st.energy_error = energy_error(e, e.energies(), e0);
  st.quiet = stop.window().quiet();
  st.quiet_window = stop.window().window();
  return st;
}

// The summary fields known at the end.
void finish_summary(const Engine& e, const StopRule& stop, const Energies& en, std::int64_t steps,
                    RunSummary& sum) {
  const double n = static_cast<double>(e.state().size());
  sum.steps = steps;
  sum.quiet_counts = to_string(e.scene().integration.quiet_counts);
  sum.quiet_window_steps = stop.window().window();
  sum.quiet_window_time = stop.window_time(e.time_step());
  sum.quiet_steps_at_end = stop.window().quiet();
  sum.simulated_time = e.time();
  sum.energy_error = energy_error(e, en, sum.energy_input);
  sum.stable_time_step_seen = e.stable_step_seen();
  sum.broken = e.broken();
  sum.broken_stretching = e.broken_stretching();
  sum.healed = e.healed();
  sum.neighbour_builds = e.neighbour_builds();
  sum.particle_steps_per_second =
      sum.wall_time > 0 ? n * static_cast<double>(steps) / sum.wall_time : 0.0;
}

// Particles, fragment labels and beams at the end of the run.
FinalState final_state_of(const Engine& e, std::vector<std::int64_t> fragment) {
  const ParticleState& s = e.state();
  FinalState f;
  for (std::size_t i = 0; i < s.size(); ++i) {
    f.x.push_back(s.x[i].x);
    f.y.push_back(s.x[i].y);
    f.z.push_back(s.x[i].z);
    f.vx.push_back(s.v[i].x);
    f.vy.push_back(s.v[i].y);
    f.vz.push_back(s.v[i].z);
    f.qw.push_back(s.q[i].w);
    f.qx.push_back(s.q[i].x);
    f.qy.push_back(s.q[i].y);
    f.qz.push_back(s.q[i].z);
    f.wx.push_back(s.w[i].x);
    f.wy.push_back(s.w[i].y);
    f.wz.push_back(s.w[i].z);
    f.radius.push_back(s.radius[i]);
    f.mass.push_back(s.mass[i]);
  }
  f.fragment = std::move(fragment);
  const BeamSet& b = e.beams();
  f.beam_i = b.i;
  f.beam_j = b.j;
  f.beam_intact = b.intact;
  f.beam_rest_length = b.rest_length;
  f.beam_heal_count = b.heal_count.empty() ? std::vector<std::int32_t>(b.size(), 0) : b.heal_count;
  return f;
}

}  // namespace

RunResult run_engine(Engine& e, const RunObserver* observer, const RunControl* control,
                     const RunProgress* resume) {
  using Clock = std::chrono::steady_clock;
  const Scene& sc = e.scene();
  const OutputParams& out = sc.output;
  const IntegrationParams& ip = sc.integration;
  const double dt = e.time_step();
  RunResult res;
  res.summary = start_summary(e, control, resume);
  RunSummary& sum = res.summary;

  Energies en = e.energies();
  const double e0 = resume ? resume->energy_input : en.total() + e.dissipated() + e.broken_energy();
  sum.energy_input = e0;
  const std::int64_t sample_every =
      out.time_series ? std::max<std::int64_t>(1, std::llround(out.time_series_interval / dt)) : 0;
  const std::int64_t check_every =
      sample_every > 0 ? std::min<std::int64_t>(sample_every, 100) : 100;
  bool contact = e.touching_wall();
  StopRule stop(e);
  std::int64_t steps = 0;
  double wall_before = 0.0;  // wall time of the loop before a restart [s]
  if (resume) {
    res.series = resume->series;
    res.bond_log = resume->bond_log;
    sum.first_contact_time = resume->first_contact_time;
    contact = resume->first_contact_time >= 0.0;
    if (resume->stop) {
      stop.restore(*resume->stop);
    } else {  // a checkpoint written before the stop rule's state was stored
      StopRule::State st = stop.state();
      st.window.quiet = resume->quiet;
      st.contact = contact;
      stop.restore(st);
    }
    steps = resume->steps;
    wall_before = resume->wall_time;
  } else {
    if (out.time_series) record_sample(e, en, res.series);
    if (contact) sum.first_contact_time = e.time();
  }
  const bool checkpoints =
      control && !control->checkpoint_path.empty() && control->checkpoint_every > 0.0;
  // Snapshots: a buffer and a schedule only when the scene asks for them.
  std::optional<Snapshot> snap;
  const std::int64_t snapshot_steps = snapshot_every(sc, dt, control, checkpoints, resume);
  if (snapshot_steps > 0) {
    snap.emplace();
    take_snapshot(e, *snap, control->snapshot_sink);
  }
  // next multiple of checkpoint_every after the current time
  double next_checkpoint = checkpoints ? (std::floor(e.time() / control->checkpoint_every) + 1.0) *
                                             control->checkpoint_every
                                       : 0.0;

  const std::int64_t steps0 = steps;
  const auto t_start = Clock::now();
  auto last_report = t_start;
  while (true) {
    if (e.time() + 0.5 * dt > ip.max_time) {
      sum.stop_reason = StopReason::max_time;
      break;
    }
    e.step();
    ++steps;
    if (out.bond_log && (!e.last_breaks().empty() || !e.last_heals().empty()))
      log_events(e, res.bond_log);
    if (!contact && e.touching_wall()) {
      contact = true;
      sum.first_contact_time = e.time();
    }
    // Stop rule, paper: a quiet window after the impact (stop_rule.hpp)
    if (stop.after_step(e)) {
      sum.stop_reason = StopReason::quiet;
      break;
    }
    const bool sample = sample_every > 0 && steps % sample_every == 0;
    if (sample || steps % check_every == 0) {
      en = e.energies();
      energy_guard(e, en, e0);
      if (sample) record_sample(e, en, res.series);
    }
    if (snap && steps % snapshot_steps == 0) take_snapshot(e, *snap, control->snapshot_sink);
    if (checkpoints && e.time() >= next_checkpoint) {
      const RunProgress p =
          progress_of(res, stop, steps,
                      wall_before + std::chrono::duration<double>(Clock::now() - t_start).count());
      write_checkpoint(e, control->checkpoint_path, &p, control->packing);
      next_checkpoint =
          (std::floor(e.time() / control->checkpoint_every) + 1.0) * control->checkpoint_every;
    }
    if (observer && observer->on_status && (steps & 31) == 0) {
      const auto now = Clock::now();
      if (std::chrono::duration<double>(now - last_report).count() >= observer->interval_seconds) {
        last_report = now;
        const double el = std::chrono::duration<double>(now - t_start).count();
        observer->on_status(status_of(e, stop, e0, el, static_cast<double>(steps - steps0)));
      }
    }
  }
  sum.wall_time = wall_before + std::chrono::duration<double>(Clock::now() - t_start).count();
  en = e.energies();
  energy_guard(e, en, e0);
  if (out.time_series && (res.series.step.empty() || res.series.step.back() != e.step_count()))
    record_sample(e, en, res.series);
  if (snap) {
    if (snap->step != e.step_count())
      take_snapshot(e, *snap, control->snapshot_sink);  // the final state
    sum.snapshots = snap->index;
  }
  finish_summary(e, stop, en, steps, sum);

  std::vector<std::int64_t> frag;
  res.fragments = fragment_table(e.state(), e.beams(), {0.0, 0.0, -1.0}, &frag);
  res.fragments.sample_names = {sc.name};
  if (out.final_state) res.final_state = final_state_of(e, std::move(frag));
  return res;
}

}  // namespace fragkit::sim
