// Impact series (paper Figs. 3-4): a sweep of impact velocities x K realizations of one
// scene, run in parallel over threads (and over MPI ranks with run_sweep_mpi), resumable
// from per-impact part files. The impact and packing functions are parameters so that a
// sweep can be tested with a fake engine.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fragkit/fragment_table.hpp"
#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/simulation.hpp"

namespace fragkit::sim {

/// Parses impact velocities [m/s]: a comma list "50,62.5,75" or a range "FROM:TO:STEP"
/// (inclusive of TO within 1e-9 STEP). Returns them sorted ascending. Throws fragkit::Error
/// (parameter) naming `spec` for an empty or non-numeric entry, a velocity that is not
/// finite and > 0, a STEP <= 0, TO < FROM, more than 100000 values, or a duplicate.
std::vector<double> parse_velocities(const std::string& spec);

/// Which seed distinguishes the realizations of one velocity.
enum class RealizationSeed {
  packing,   ///< sample.seed = base + r: a new packing per realization (each built once)
  disorder,  ///< breaking.disorder_seed = base + r: one packing, new Weibull thresholds
};
/// "packing" or "disorder".
const char* to_string(RealizationSeed v);
/// Inverse of to_string; throws fragkit::Error (parameter) naming the allowed values.
RealizationSeed realization_seed_from_string(const std::string& s);

/// What a sweep runs and how.
struct SweepParams {
  std::vector<double> velocities;  ///< impact speeds v0 [m/s], ascending, distinct
  int realizations = 1;            ///< K impacts per velocity
  RealizationSeed vary = RealizationSeed::packing;
  std::uint64_t base_seed = 1;  ///< seed of realization 0; realization r uses base + r
  int jobs = 0;                 ///< impacts run at once on this machine; 0 = cores / impact_threads
  int impact_threads = 1;       ///< OpenMP threads per impact (results depend on it, not on jobs)
  bool keep_final_state = false;    ///< keep each impact's FinalState in memory (snapshots)
  std::filesystem::path parts_dir;  ///< per-impact part files (resume); empty = no resume files
  /// if set: ParaView snapshots of each impact's final state (<name>.xdmf +
  std::filesystem::path final_state_dir;
  ///< .h5, <name>_particles.vtp, <name>_beams.vtp)

  /// Throws fragkit::Error (parameter) "SweepParams::<field> = <value>. Violated constraint: ..."
  /// for no velocities, unsorted or repeated or non-positive velocities, realizations < 1,
  /// jobs < 0, impact_threads < 1; and, against the scene, vary = disorder without Weibull
  /// disorder (breaking.weibull_shape = 0), or vary = packing with K > 1 and a packing file.
  void validate(const Scene& scene) const;
};

/// One impact of the sweep.
struct ImpactTask {
  std::int64_t id = 0;     ///< sample id in the sweep table: velocity index * K + realization
  std::string name;        ///< sample name, e.g. "v075_r02" (see impact_name)
  double velocity = 0;     ///< v0 [m/s]
  int realization = 0;     ///< r in [0, K)
  std::uint64_t seed = 0;  ///< the varied seed, base_seed + r
};

/// "v075_r02" for 75 m/s, realization 2; "v062p5_r02" for 62.5 m/s (width >= 3 and 2 digits).
std::string impact_name(double velocity, int realization);

/// Every impact of the sweep, by id (velocity-major).
std::vector<ImpactTask> plan_sweep(const SweepParams& params);

/// The scene of one impact: velocity and varied seed set, integration.threads =
/// impact_threads, no progress line, no time series / bond log / snapshots, final state
/// only with keep_final_state or final_state_dir.
Scene impact_scene(const Scene& base, const SweepParams& params, const ImpactTask& task);

/// What is kept of one impact.
struct ImpactRecord {
  ImpactTask task;
  std::int64_t steps = 0;  ///< steps taken
  /// wall time of the step loop [s] (the one column that varies between runs)
  double wall_time = 0;
  std::int8_t stop_reason = 0;  ///< StopReason as integer (0 quiet, 1 max_time)
  double energy_error = 0;      ///< relative energy error at the end [1]
  std::int64_t particles = 0;   ///< N
  std::int64_t broken = 0;      ///< beams broken
  std::int64_t healed = 0;      ///< beams inserted by healing
  FragmentTable fragments;      ///< this impact's fragments, all with sample id 0
  FinalState final_state;       ///< empty unless keep_final_state (never stored in part files)
  bool resumed = false;         ///< read back from a part file instead of run
};

/// Progress of a sweep, reported after each finished impact.
struct SweepProgress {
  std::size_t done = 0;        ///< impacts finished in this process (run, not resumed)
  std::size_t total = 0;       ///< impacts this process has to run
  std::size_t resumed = 0;     ///< impacts found finished in part files
  double elapsed_seconds = 0;  ///< wall time since the sweep started [s]
  double eta_seconds = 0;      ///< estimated wall time left [s] (throughput so far)
  std::string last;            ///< name of the impact just finished
  double last_wall_time = 0;   ///< its step-loop wall time [s]
};

/// Runs one impact (default: run_impact without observer).
using ImpactFunction = std::function<RunResult(const Scene&, const Packing&)>;
/// Builds the packing of a scene's sample with the given OpenMP threads (default: load_sample).
using PackingFunction = std::function<Packing(const SampleParams&, int threads)>;
using ProgressFunction = std::function<void(const SweepProgress&)>;

ImpactFunction default_impact_function();
PackingFunction default_packing_function();

/// Everything a sweep produced.
struct SweepResult {
  std::vector<ImpactRecord> impacts;  ///< by task id (all of them on rank 0 / single process)
  std::size_t ran = 0;                ///< impacts run now (over all ranks)
  std::size_t resumed = 0;            ///< impacts read from part files (over all ranks)
  double wall_time = 0;               ///< wall time of the sweep [s]
  bool complete = true;  ///< false on MPI ranks other than 0 (they hold only their share)
};

/// Runs the sweep on this machine: `jobs` worker threads take impacts in realization-major
/// order; each packing is built once (serialised, with all threads) and dropped after its
/// last impact. With parts_dir set, an impact whose part file exists (and matches scene_text,
/// velocity and seed) is read instead of run, and each finished impact is written there
/// atomically. Results are independent of jobs and scheduling. `scene_text` is the scene as
/// the user gave it (stored in part and sweep files). On an impact's error the remaining
/// impacts are not started, running ones finish (and are saved), and the first error is
/// rethrown. Throws fragkit::Error for invalid params (see SweepParams::validate).
SweepResult run_sweep(const Scene& scene, const std::string& scene_text, const SweepParams& params,
                      const ImpactFunction& impact = default_impact_function(),
                      const PackingFunction& packing = default_packing_function(),
                      const ProgressFunction& progress = {});

/// MPI process state for a sweep under mpirun (MPI_Init_thread on construction, MPI_Finalize
/// on destruction). Without MPI support compiled in: rank 0 of 1, and enabled() is false.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// True when fragkit was built with MPI.
  static bool enabled();
  /// True when the process was started by mpirun/mpiexec with more than one rank (Open MPI,
  /// MPICH or PMI environment variables).
  static bool launched_by_mpirun();

 private:
  int rank_ = 0;
  int size_ = 1;
  bool initialized_here_ = false;
};

/// The sweep over MPI ranks: the realization-major order is cut into `size` contiguous blocks
/// (rank r runs impacts [r n / size, (r + 1) n / size)), so each packing is built on few ranks,
/// with run_sweep's threads and resume on each rank; the records are gathered on rank 0,
/// which returns them all (complete = true), identical to run_sweep for the same params
/// (except wall_time). Other ranks return their share (complete = false). If any rank fails,
/// every rank throws fragkit::Error (rank 0 naming the failed ranks and the first message).
/// Throws fragkit::Error (parameter) when fragkit was built without MPI and size would be > 1.
SweepResult run_sweep_mpi(const MpiSession& mpi, const Scene& scene, const std::string& scene_text,
                          const SweepParams& params,
                          const ImpactFunction& impact = default_impact_function(),
                          const PackingFunction& packing = default_packing_function(),
                          const ProgressFunction& progress = {});

/// The sweep table: every impact's fragments in one table, sample id = task id, sample_names
/// = task names, m0 = mean sphere mass of the impacts (mass_rel = mass / m0; the per-impact
/// sphere masses are in the sweep file's /impacts/m0), detection_limit = the smallest, program
/// "fragsim sweep", configuration = scene_text. Throws fragkit::Error (data) if impacts mix
/// tables with and without the simulation columns.
FragmentTable merge_fragments(const std::vector<ImpactRecord>& impacts,
                              const std::string& scene_text);

namespace detail {
/// Binary (de)serialisation of records for the MPI gather (FinalState not included).
std::vector<char> pack_records(const std::vector<ImpactRecord>& records);
std::vector<ImpactRecord> unpack_records(const std::vector<char>& bytes);
/// Realization-major execution order of the plan (ids).
std::vector<std::size_t> execution_order(const SweepParams& params);
/// run_sweep on the subset of the plan given by ids (the MPI share of one rank).
SweepResult run_sweep_subset(const Scene& scene, const std::string& scene_text,
                             const SweepParams& params, const std::vector<std::size_t>& ids,
                             const ImpactFunction& impact, const PackingFunction& packing,
                             const ProgressFunction& progress);
}  // namespace detail

}  // namespace fragkit::sim
