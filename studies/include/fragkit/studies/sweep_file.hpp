// The sweep file (HDF5) and the per-impact part files a sweep resumes from.
//
// Sweep file layout:
//   /fragments            every impact's fragments as one fragment table (fragfit reads it);
//                         sample id = impact id, sample_names "v075_r02"
//   /impacts/<column>     one entry per impact id: velocity [m/s], realization, seed, steps,
//                         wall_time [s], stop_reason (0 quiet, 1 max_time), energy_error [1],
//                         m0 [kg] (sphere mass), particles, broken, healed
//   /aggregates/<column>  per velocity: velocity [m/s], realizations, m_max_mean, m_max_err,
//                         m_2nd_mean, m_2nd_err [1] (M/M0 of each impact); attributes v_c,
//                         v_c_err [m/s], v_c_at_edge, bootstrap
//   /scene                the scene text; root attributes: realizations, vary, base_seed,
//                         impact_threads, program
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragkit/fragment_table.hpp"
#include "fragkit/studies/largest_fragments.hpp"
#include "fragkit/studies/sweep.hpp"

namespace fragkit::sim {

/// A sweep file read back.
struct SweepFile {
  FragmentTable fragments;                ///< /fragments
  std::vector<double> velocity;           ///< [m/s] per impact id
  std::vector<std::int64_t> realization;  ///< per impact id
  std::vector<std::int64_t> seed;         ///< varied seed per impact id
  std::vector<std::int64_t> steps;
  std::vector<double> wall_time;          ///< [s]
  std::vector<std::int64_t> stop_reason;  ///< 0 quiet, 1 max_time
  std::vector<double> energy_error;       ///< [1]
  std::vector<double> m0;                 ///< sphere mass of each impact [kg]
  std::vector<std::int64_t> particles, broken, healed;
  std::vector<VelocityAverage> aggregates;  ///< /aggregates rows
  CriticalVelocity critical;                ///< /aggregates attributes
  std::string scene_text;                   ///< /scene
  std::int64_t realizations = 0;            ///< K
  std::string vary;                         ///< "packing" or "disorder"

  std::size_t impacts() const { return velocity.size(); }
  /// The fragments with mass_rel = mass / m0 of their own impact (what M_max/M0 and F(m)
  /// use when the sphere mass differs between packings). Not re-validated.
  FragmentTable fragments_relative_to_impact() const;
};

/// Per-velocity aggregates and v_c of a sweep (bootstrap resamples seeded by `seed`).
struct SweepAggregates {
  std::vector<VelocityAverage> by_velocity;
  CriticalVelocity critical;
};
SweepAggregates aggregate_sweep(const FragmentTable& relative_table,
                                const std::vector<double>& velocity, int bootstrap = 200,
                                std::uint64_t seed = 1);

/// Writes the sweep file atomically (temporary name, renamed when complete). `result` must be
/// complete (every impact id present). Aggregates use per-impact M0 and `bootstrap` resamples.
void write_sweep_file(const std::filesystem::path& path, const SweepResult& result,
                      const SweepParams& params, const std::string& scene_text,
                      int bootstrap = 200);

/// Reads a sweep file; throws fragkit::Error (input_file) naming the file and the missing or
/// inconsistent dataset (e.g. /impacts/velocity shorter than the number of sample ids).
SweepFile read_sweep_file(const std::filesystem::path& path);

/// Part file of one impact: <parts_dir>/<task name>.h5 holding its fragments, its record
/// as attributes of /impact, and the scene text.
std::filesystem::path part_path(const std::filesystem::path& parts_dir, const ImpactTask& task);
/// Writes a part file atomically.
void write_part_file(const std::filesystem::path& path, const ImpactRecord& record,
                     const SweepParams& params, const std::string& scene_text);
/// Reads a part file written for `task`; throws fragkit::Error (input_file) naming the file
/// when it was written by a different sweep (scene text, velocity, seed, vary or impact
/// threads differ), so stale parts are never mixed in silently.
ImpactRecord read_part_file(const std::filesystem::path& path, const ImpactTask& task,
                            const SweepParams& params, const std::string& scene_text);

}  // namespace fragkit::sim
