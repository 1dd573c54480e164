// The run API: one impact of a bonded-particle sphere on the wall, from a Scene and a
// Packing to fragments, time series, bond log and final state. All results are plain
// structure-of-arrays (std::vector columns, SI units) so a run file writer needs no
// knowledge of the engine's internals.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fragkit/fragment_table.hpp"
#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/stop_rule.hpp"

namespace fragkit::sim {

/// Energies, counts and wall force sampled every OutputParams::time_series_interval.
/// One entry per sample in every column.
struct TimeSeries {
  std::vector<std::int64_t> step;             ///< step number
  std::vector<double> time;                   ///< simulated time [s]
  std::vector<double> kinetic_translational;  ///< sum m v^2 / 2 [J]
  std::vector<double> kinetic_rotational;     ///< sum J w^2 / 2 [J]
  std::vector<double> beam_elastic;           ///< elastic energy of intact beams [J]
  std::vector<double> contact_elastic;        ///< Hertz energy of particle and wall contacts [J]
  std::vector<double> dissipated;             ///< cumulative work of damping and friction [J]
  /// cumulative elastic energy carried off by broken beams [J]
  std::vector<double> broken_beam_energy;
  std::vector<std::int64_t> broken;  ///< cumulative number of beams broken
  std::vector<std::int64_t> healed;  ///< cumulative number of beams inserted by healing
  std::vector<double> wall_force;    ///< total normal force of the wall on the sample [N]

  std::size_t size() const { return time.size(); }
};

/// What happened to a beam.
enum class BondEventKind : std::int8_t {
  broken_stretching = 0,  ///< broke with the strain term eps|eps|/eps_th^2 the larger one
  broken_bending = 1,     ///< broke with the bending/shear term max|Theta|/Theta_th the larger one
  healed = 2,             ///< a new undeformed beam was inserted (healing)
};

/// Every break and heal, in the order they happened (within a step: by beam index).
struct BondLog {
  std::vector<double> time;        ///< simulated time [s]
  std::vector<std::int64_t> step;  ///< step number
  std::vector<std::int32_t> i, j;  ///< particle indices of the pair (i < j)
  std::vector<double> x, y, z;     ///< midpoint of the pair [m]
  std::vector<std::int8_t> kind;   ///< BondEventKind as integer (0 stretch, 1 bend, 2 heal)

  std::size_t size() const { return time.size(); }
};

/// Final particle and beam states (only filled when OutputParams::final_state).
struct FinalState {
  // particles, one entry each
  std::vector<double> x, y, z;         ///< position [m]
  std::vector<double> vx, vy, vz;      ///< velocity [m/s]
  std::vector<double> qw, qx, qy, qz;  ///< orientation quaternion (body to world) [1]
  std::vector<double> wx, wy, wz;      ///< angular velocity, world frame [rad/s]
  std::vector<double> radius;          ///< [m]
  std::vector<double> mass;            ///< [kg]
  std::vector<std::int64_t> fragment;  ///< fragment id (row in RunResult::fragments)
  // beams, one entry each (initial beams first, then beams created for healing)
  std::vector<std::int32_t> beam_i, beam_j;   ///< particle indices (i < j)
  std::vector<std::uint8_t> beam_intact;      ///< 1 intact, 0 broken
  std::vector<double> beam_rest_length;       ///< current rest length l0 [m]
  std::vector<std::int32_t> beam_heal_count;  ///< how often this pair healed
};

/// Why the run stopped.
enum class StopReason : std::int8_t {
  quiet = 0,     ///< the quiet window was full (stop_rule.hpp): RunSummary::quiet_window_steps
                 ///< counted steps without an event of IntegrationParams::quiet_counts
  max_time = 1,  ///< reached IntegrationParams::max_time
};
const char* to_string(StopReason r);
/// "openings", "breaks" or "breaks_and_heals" (the scene key's names).
const char* to_string(QuietCounts c);

/// Run summary a person reads (and the run file stores as attributes).
struct RunSummary {
  std::int64_t steps = 0;       ///< steps taken
  double simulated_time = 0.0;  ///< [s]
  double wall_time = 0.0;       ///< wall-clock time of the step loop [s]
  double time_step = 0.0;       ///< dt used [s]
  /// stable bound dt_max derived from the stiffest beam/contact [s]
  double stable_time_step = 0.0;
  /// the smallest stable bound of the state during the run (contacts at their overlaps,
  /// Engine::stable_step_seen) [s]; dt stayed below it
  double stable_time_step_seen = 0.0;
  StopReason stop_reason = StopReason::max_time;
  /// the stop rule's window W = max(quiet_steps, ceil(quiet_time / dt)) [steps]
  std::int64_t quiet_window_steps = 0;
  double quiet_window_time = 0.0;       ///< W dt [s]
  std::string quiet_counts;             ///< the events that restarted it (integration.quiet_counts)
  std::int64_t quiet_steps_at_end = 0;  ///< counted quiet steps when the run stopped (W if quiet)
  double first_contact_time = -1.0;     ///< first wall contact [s]; < 0 if never
  double energy_input = 0.0;            ///< kinetic + elastic energy at t = 0 [J]
  double energy_error = 0.0;  ///< (E_now + dissipated + broken - E_input) / E_input at the end [1]
  std::int64_t beams_initial = 0;      ///< beams at t = 0
  std::int64_t broken = 0;             ///< beams broken
  std::int64_t broken_stretching = 0;  ///< of which by the strain term
  std::int64_t healed = 0;             ///< beams inserted by healing
  /// contact neighbour-list builds (engine life, checkpoints included)
  std::int64_t neighbour_builds = 0;
  std::int64_t particles = 0;  ///< N
  // which density (sample_density.hpp)
  std::string density_kind;       ///< sample.density_kind: "particle" or "bulk"
  double particle_density = 0.0;  ///< the particles' material density used [kg/m^3]
  double sample_mass = 0.0;       ///< sum of the particle masses m0 [kg]
  /// D of the sphere a bulk density refers to (bulk_sphere_diameter) [m]
  double bulk_diameter = 0.0;
  double bulk_density = 0.0;               ///< sample_mass / (pi D^3 / 6) [kg/m^3]
  double particle_steps_per_second = 0.0;  ///< N * steps / wall_time
  int threads = 1;                         ///< OpenMP threads used
  std::string integrator;                  ///< "velocity_verlet" or "gear5"
  std::int64_t snapshots = 0;  ///< interval snapshots taken (0 unless OutputParams::snapshots)
};

/// Everything a run produces.
struct RunResult {
  FragmentTable fragments;  ///< source simulation, m0 = sphere mass, detection_limit = one particle
  TimeSeries series;        ///< empty unless OutputParams::time_series
  BondLog bond_log;         ///< empty unless OutputParams::bond_log
  FinalState final_state;   ///< empty unless OutputParams::final_state
  RunSummary summary;
};

/// A status report for the stderr status line, given every ~0.5 s of wall time.
struct RunStatus {
  std::int64_t step = 0;
  double time = 0.0;      ///< simulated time [s]
  double max_time = 0.0;  ///< IntegrationParams::max_time [s]
  double particle_steps_per_second = 0.0;
  /// wall time to max_time at the current rate [s] (upper bound)
  double estimated_seconds_left = 0.0;
  std::int64_t broken = 0;
  std::int64_t healed = 0;
  double energy_error = 0.0;      ///< as RunSummary::energy_error [1]
  std::int64_t quiet = 0;         ///< counted quiet steps so far (stop rule)
  std::int64_t quiet_window = 0;  ///< the window they must reach [steps]
};

/// Receives status reports during a run (called on the calling thread, between steps).
struct RunObserver {
  std::function<void(const RunStatus&)> on_status;
  double interval_seconds = 0.5;  ///< wall time between reports [s]
};

/// One interval snapshot (OutputParams::snapshots): particles and beams at one instant.
/// Taken at step 0, every round(snapshot_interval / dt) steps, and after the last step (unless
/// that step was a snapshot step), so a run of S steps at k steps per snapshot gives
/// floor(S / k) + 1 snapshots, plus one when S is not a multiple of k; the last one is the
/// final state.
struct Snapshot {
  std::int64_t index = 0;              ///< 0, 1, 2, ... in time order
  std::int64_t step = 0;               ///< step number
  double time = 0.0;                   ///< simulated time [s]
  std::vector<double> position;        ///< n x 3, row-major [m]
  std::vector<double> velocity;        ///< n x 3, row-major [m/s]
  std::vector<double> radius;          ///< n [m]
  std::vector<std::int64_t> fragment;  ///< fragment id per particle at this instant (union-find
                                       ///< over intact beams, label_fragments)
  std::int64_t fragments = 0;          ///< number of fragments at this instant
  std::vector<std::int32_t>
      beam_pairs;  ///< m x 2 particle indices (beams created by healing appended)
  std::vector<std::uint8_t>
      beam_state;  ///< m, BeamState: 0 broken, 1 intact, 2 intact after healing
};

/// Receives each snapshot as it is taken (on the calling thread, between steps). The object
/// passed is a buffer the run loop reuses: copy what must outlive the call.
using SnapshotSink = std::function<void(const Snapshot&)>;

/// Checkpoints during a run (fragsim run --checkpoint FILE --checkpoint-every SECONDS), and
/// where interval snapshots go.
struct RunControl {
  /// checkpoint file, replaced atomically each time; empty: none
  std::filesystem::path checkpoint_path;
  double checkpoint_every = 0.0;  ///< simulated time between checkpoints [s]; <= 0: none
  /// input packing stored with the checkpoint (run_impact sets it)
  const Packing* packing = nullptr;
  /// Receives the snapshots when the scene has output.snapshots (required then; never called
  /// otherwise). Snapshots are handed over as they are taken, never buffered by the run loop.
  SnapshotSink snapshot_sink;
};

/// The run loop's own state between steps, stored in checkpoints next to the engine's.
struct RunProgress {
  TimeSeries series;                 ///< samples so far
  BondLog bond_log;                  ///< events so far
  double energy_input = 0.0;         ///< energy at t = 0 [J] (guard and energy error)
  double first_contact_time = -1.0;  ///< [s]; < 0 before wall contact
  std::int64_t quiet = 0;            ///< counted quiet steps (StopRule, as in the status line)
  /// the stop rule's complete state (checkpoints written before it existed: absent)
  std::optional<StopRule::State> stop;
  std::int64_t steps = 0;          ///< steps since the run started (sampling phase)
  std::int64_t beams_initial = 0;  ///< beams at t = 0
  double wall_time = 0.0;          ///< wall-clock time of the step loop so far [s]
};

/// Runs one impact: the packing is placed just above the wall z = 0 (lowest particle
/// touching it) moving at -impact.velocity along z, integrated until StopReason. Throws
/// fragkit::Error (parameter) for a time step above the stable bound (naming the bound),
/// and (numerical) when the blow-up guard fires (NaN, or energy above what went in),
/// naming the step, particle and quantity. The scene is validated by the caller.
RunResult run_impact(const Scene& scene, const Packing& packing,
                     const RunObserver* observer = nullptr, const RunControl* control = nullptr);

class Engine;

/// The packing moved so that its centre of mass lies on the z axis and its lowest
/// particle just touches the wall z = 0 (same radii and bonds).
Packing place_on_wall(const Packing& packing);

/// The run loop on a prepared engine (run_impact = place_on_wall, Engine, initial velocity
/// -v0 z, run_engine). Energy guard: E_kin + E_elastic + dissipated + broken-beam energy
/// above 1.05 x the energy at the start throws fragkit::Error (numerical).
/// control: checkpoints every control->checkpoint_every of simulated time (after the step
/// that crosses a multiple of it). resume: continue a run from a checkpoint's progress
/// (the engine restored from the same checkpoint); the result is bit-identical to the
/// uninterrupted run's except for wall times.
/// Snapshots (scene output.snapshots): given to control->snapshot_sink; no buffer exists when
/// the key is false. Throws fragkit::Error (parameter) naming output.snapshots when snapshots
/// are asked for without a sink, or together with checkpoints or a resume (the snapshots of
/// the interrupted part would be lost, so the combination is refused).
RunResult run_engine(Engine& engine, const RunObserver* observer = nullptr,
                     const RunControl* control = nullptr, const RunProgress* resume = nullptr);

}  // namespace fragkit::sim
