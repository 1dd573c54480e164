// Work-precision study of one impact: how fragment
// count, M_max/M0, M_2nd/M0, the exponent tau and the energy error change with the time
// step (integration.safety), the integrator and the particle count N, each against the run
// time; and how the error of tau falls with the number of realizations of a sweep. Runs go
// through an injectable runner so tests can use hand-built samples.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/simulation.hpp"

namespace fragkit::sim {

/// The axes of the study; an empty list (or realizations = 0) switches an axis off.
struct PrecisionParams {
  std::vector<double> safety = {
      0.1, 0.2, 0.4, 0.8};  ///< integration.safety values of the dt axis [1], each in (0, 1]
  std::vector<Integrator> integrators = {Integrator::velocity_verlet,
                                         Integrator::gear5};  ///< dt axis integrators
  int noise_seeds = 3;  ///< packing seeds (sample.seed + s, s < noise_seeds) run at the reference
                        ///< dt: the noise floor
  /// rerun the reference with impact.velocity x (1 + chaos_perturbation): same packing and
  /// dt, a physically irrelevant change of the initial state, so its difference from the
  /// reference is the trajectory chaos alone (a thread-count change was tried first: the
  /// engine gives bit-identical results on 1 and 2 threads, so it probes nothing)
  bool chaos_probe = true;
  /// relative change of the impact velocity in the chaos probe [1], in (0, 0.01]
  double chaos_perturbation = 1e-6;
  std::vector<std::int64_t> particles = {500, 1000, 2000,
                                         4000};  ///< sample.target_particles of the N axis
  int realizations = 8;   ///< K impacts (packing seeds) of the realizations axis; 0 = off
  int fit_bootstrap = 0;  ///< bootstrap resamples of each tau fit (0: Fisher errors)

  /// Throws fragkit::Error (parameter) "PrecisionParams::<field> = <value>. Violated
  /// constraint: ..." for a safety outside (0, 1] or repeated, a repeated integrator, safety
  /// without integrators or the reverse,
  /// noise_seeds < 2 (or > 100) with the dt axis on, particles < 2 or repeated,
  /// realizations < 0 or > 10000 (or == 1: one realization has no curve), fit_bootstrap < 0,
  /// chaos_perturbation outside (0, 0.01],
  /// or all axes off.
  void validate() const;
};

/// Parses a comma list of safety factors "0.1,0.2" (or "none": the axis off). Throws
/// fragkit::Error (parameter) naming `option` and the bad entry.
std::vector<double> parse_safety_list(const std::string& spec, const std::string& option);
/// Parses "velocity_verlet,gear5" (or "none"). Throws fragkit::Error naming `option`.
std::vector<Integrator> parse_integrator_list(const std::string& spec, const std::string& option);
/// Parses a comma list of particle counts "500,1000" (or "none"). Throws naming `option`.
std::vector<std::int64_t> parse_particle_list(const std::string& spec, const std::string& option);
/// "velocity_verlet" or "gear5".
const char* to_string(Integrator i);

/// The exponent of F(m) fitted by the fit module's pipeline (fit::fit_dataset, as `fragfit
/// fit` runs it with the table's detection limit).
struct TauFit {
  /// chosen model, or "none" when no model is usable (or no fit module)
  std::string model = "none";
  double tau = 0, tau_err = 0;  ///< exponent and its error [1]; NaN when model = "none"
  double n_tail = 0;            ///< fragments in the fitted range
  std::string verdict;          ///< the pipeline's one-sentence verdict (why unusable, if so)
  bool usable() const { return model != "none"; }
};

/// Fits F(m) of the masses m/M0 in `mass_rel` (detection limit `detection_limit_rel` [1]).
/// Without the fit module: model "none", verdict saying so.
TauFit fit_tau(const std::vector<double>& mass_rel, double detection_limit_rel, int bootstrap,
               const std::string& name);

/// One impact of the study and what came out of it.
struct PrecisionRun {
  std::string integrator;       ///< "velocity_verlet" or "gear5"
  double safety = 0;            ///< integration.safety [1]
  std::int64_t particles = 0;   ///< N of the packing (as packed)
  std::uint64_t seed = 0;       ///< sample.seed
  int threads = 0;              ///< OpenMP threads the run used
  double velocity = 0;          ///< impact.velocity [m/s]
  double time_step_s = 0;       ///< dt used [s]
  double simulated_time_s = 0;  ///< [s]
  std::int64_t steps = 0;
  std::string stop_reason;  ///< "quiet", "max_time" or "blow-up" (then only the error is kept)
  double wall_time_s = 0;   ///< step-loop wall time [s]
  /// packing + bonding wall time of this run's sample [s] (measured once per sample)
  double pack_time_s = 0;
  std::int64_t fragments = 0;
  double m_max_rel = 0, m_2nd_rel = 0;  ///< M_max/M0, M_2nd/M0 [1]
  double energy_error = 0;              ///< RunSummary::energy_error at the end [1]
  TauFit tau;
  std::vector<double> mass_rel;    ///< fragment masses m/M0 [1] (pooled by the realizations axis)
  double detection_limit_rel = 0;  ///< one particle's mass / M0 [1]
  bool reused = false;  ///< the same scene ran earlier in the study; its result is copied
  std::string error;    ///< message of a run that failed (blow-up), else empty
};

/// Pooled exponent of the first k realizations.
struct RealizationRow {
  int k = 0;                          ///< realizations pooled
  double cumulative_wall_time_s = 0;  ///< step-loop + packing wall time of the first k impacts [s]
  std::int64_t fragments = 0;         ///< fragments pooled
  TauFit pooled;                      ///< fit of the pooled m/M0
  TauFit single;                      ///< fit of realization k alone
};

/// Everything the study measured.
struct PrecisionStudy {
  std::vector<PrecisionRun> dt_runs;  ///< per integrator, per safety (seed = base)
  /// reference integrator and dt, seeds base .. base + noise_seeds - 1
  std::vector<PrecisionRun> noise_runs;
  std::vector<PrecisionRun> chaos_runs;  ///< the reference rerun with a perturbed impact velocity
                                         ///< (chaos_probe; empty if off)
  std::vector<PrecisionRun> n_runs;      ///< per N, at the scene's integrator and safety
  std::vector<PrecisionRun> realization_runs;  ///< the sweep's impacts (packing seeds base + r)
  std::vector<RealizationRow> realizations;
  double velocity = 0;          ///< impact.velocity of every run [m/s]
  std::string base_integrator;  ///< the scene's integrator (N and realizations axes)
  double base_safety = 0;       ///< the scene's safety (N and realizations axes)
  double reference_safety = 0;  ///< smallest safety of the dt axis (velocity Verlet if present)
  std::string reference_integrator;
  double total_wall_time_s = 0;  ///< wall time of the whole study [s]
};

/// Runs one impact of a scene; returns its result and the packing wall time [s].
struct RunnerResult {
  RunResult result;
  double pack_time_s = 0;
};
using PrecisionRunner = std::function<RunnerResult(const Scene&)>;
/// load_sample (packing cache of the scene honoured) + run_impact.
PrecisionRunner default_precision_runner();
/// Called after each run with the axis name ("dt", "noise", "N", "realizations"), the run,
/// and runs done / planned.
using PrecisionProgress =
    std::function<void(const std::string& axis, const PrecisionRun&, int done, int total)>;

/// Runs the study on `scene` (validated by the caller; output is switched to summary and
/// fragments only, no progress line). A scene that appears twice (e.g. the default dt in the
/// dt axis, N axis and realization 0) is run once; later rows are copies marked reused. A
/// run the blow-up guard stops (too large a dt) is kept as a row with stop_reason "blow-up"
/// and its message; any other error propagates. The realizations are the impacts of
/// `fragsim sweep -v <velocity> -k K` (sweep.hpp plan_sweep/impact_scene, vary packing).
PrecisionStudy run_precision_study(const Scene& scene, const PrecisionParams& params,
                                   const PrecisionRunner& runner = default_precision_runner(),
                                   const PrecisionProgress& progress = {});

/// Error of one quantity against its reference and the noise floor.
struct QuantityError {
  double error = 0;  ///< |value - reference| (energy: |energy_error| itself) [unit of the quantity]
  double floor = 0;  ///< sample standard deviation over the noise seeds (NaN if unknown)
  bool defined = false;      ///< both values usable
  bool above_floor = false;  ///< error > 2 x floor
  double chaos = 0;          ///< |chaos rerun - reference| of this quantity (NaN if unknown)
};

/// Errors of a run against a reference run, with floors from the noise runs (may be empty).
struct RunErrors {
  QuantityError fragments_rel;  ///< |n - n_ref| / n_ref [1]
  QuantityError m_max;          ///< |M_max - M_max,ref| / M0 [1]
  QuantityError m_2nd;          ///< |M_2nd - M_2nd,ref| / M0 [1]
  QuantityError tau;            ///< |tau - tau_ref| [1]
  QuantityError energy;         ///< |energy_error| [1]
};
/// chaos: the chaos reruns of the reference (may be empty).
RunErrors run_errors(const PrecisionRun& run, const PrecisionRun& reference,
                     const std::vector<PrecisionRun>& noise,
                     const std::vector<PrecisionRun>& chaos = {});

/// The reference of the dt axis: the smallest safety of velocity Verlet (else of the first
/// integrator). Throws fragkit::Error (data) when the dt axis is empty or the reference failed.
const PrecisionRun& dt_reference(const PrecisionStudy& s);

/// Cost model of one integrator's dt-axis runs: wall = a steps N + b t_sim N, a [s] per
/// particle-step (the step's work) and b [s] per particle and simulated second (work per
/// simulated time: neighbour-list rebuilds, which follow how far particles move, not how
/// many steps it takes). Least squares over the runs that ran (not reused); a or b is
/// clamped to 0 if the fit makes it negative, b = 0 when the runs cannot separate the two.
struct CostModel {
  double per_particle_step_s = std::nan("");    ///< a [s]
  double per_particle_second_s = std::nan("");  ///< b [s per particle per simulated s]
  int runs = 0;                                 ///< runs fitted
  /// a steps N + b t_sim N [s] (NaN without runs)
  double cost(const PrecisionRun& r) const;
};
CostModel fit_cost_model(const std::vector<PrecisionRun>& dt_runs, const std::string& integrator);

/// Writes into out_dir (created if missing), each file atomically:
///   precision_dt.csv, precision_noise.csv (the noise-floor seeds), precision_n.csv,
///   precision_realizations.csv (units in column names; errors against the references),
///   precision.md (tables, noise floor, recommended setting and why),
///   precision.gnuplot and, with plots, precision.png + precision.svg (work-precision plot).
/// Returns the files written. With plots and no gnuplot on PATH, throws fragkit::Error
/// (output) after the tables are written.
std::vector<std::filesystem::path> write_precision_outputs(const PrecisionStudy& study,
                                                           const PrecisionParams& params,
                                                           const std::filesystem::path& out_dir,
                                                           bool plots);

}  // namespace fragkit::sim
