// Analyses of a sweep file: <M_max>, <M_2nd> and v_c (paper Fig. 3a), the fragment mass
// distribution F(m) per velocity (Fig. 3b) and the distribution of the angle Phi between
// fragment velocities and the impact direction (Fig. 4), as CSV tables and gnuplot plots.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragkit/sim/largest_fragments.hpp"
#include "fragkit/sim/sweep_file.hpp"

namespace fragkit::sim {

/// Options of `fragsim analyze`.
struct AnalysisParams {
  int phi_bins = 18;                ///< bins of Phi over [0, 180] degrees
  int mass_bins_per_decade = 5;     ///< logarithmic bins of m/M0 for F(m)
  int min_particles = 1;            ///< fragments with fewer particles are left out of P(Phi)
  int bootstrap = 200;              ///< resamples for the error of v_c
  std::uint64_t seed = 1;           ///< bootstrap seed
  bool plots = true;                ///< run gnuplot for PNG + SVG plots
  bool fits = true;                 ///< fit F(m) with the fit module's pipeline (when built with it)
  int fit_bootstrap = 0;            ///< bootstrap resamples for the exponent's confidence interval (0: Fisher errors only)
  bool fit_exclude_largest = false; ///< leave each impact's largest fragment out of the fits

  /// Throws fragkit::Error (parameter) "AnalysisParams::<field> = ..." for phi_bins < 1 or
  /// > 3600, mass_bins_per_decade < 1 or > 100, min_particles < 1, bootstrap or fit_bootstrap < 0.
  void validate() const;
};

/// One histogram bin of a per-velocity distribution.
struct HistogramBin {
  double velocity = 0;   ///< v0 [m/s]
  double lo = 0, hi = 0; ///< bin edges (Phi: degrees; m: m/M0)
  double center = 0;     ///< arithmetic (Phi) or geometric (m) centre
  std::int64_t count = 0;///< fragments in the bin, over all realizations of v0
  double value = 0;      ///< P(Phi) [1/degree] (normalised to 1 over [0, 180]) or F(m) (see below)
};

/// P(Phi) per velocity: fragments with at least min_particles particles, Phi (radians in the
/// table, here degrees) binned over [0, 180]; value = count / (fragments at v0 x bin width),
/// so that the sum of value x width is 1 at each velocity (a velocity without qualifying
/// fragments gives zeros). Throws fragkit::Error (data) if the table has no phi column.
std::vector<HistogramBin> phi_distribution(const SweepFile& f, const AnalysisParams& p);

/// F(m) per velocity: m = mass / M0 of its impact in logarithmic bins (mass_bins_per_decade)
/// from the smallest m in the sweep (one particle, as a rule) to 1;
/// value = count / (realizations at v0 x bin width in m/M0): fragments per impact per unit
/// of m/M0.
std::vector<HistogramBin> mass_distribution(const SweepFile& f, const AnalysisParams& p);

/// The exponent fit of one F(m) dataset (a velocity, or all velocities >= v_c pooled).
struct MassFitRow {
  std::string dataset;      ///< "v075" or "at_and_above_vc"
  double velocity = 0;      ///< v0 [m/s]; 0 for the pooled dataset
  std::string model;        ///< chosen model ("powerlaw", "truncated", "cutoff") or "none"
  double tau = 0, tau_err = 0;  ///< exponent and its error [1] (NaN without a usable model)
  double xmin = 0;          ///< lower end of the fitted range [m/M0]
  double n_tail = 0;        ///< fragments in the fitted range
  std::string verdict;      ///< the fit module's one-sentence verdict
};

/// F(m) fits (paper Fig. 3b) with the fit module's pipeline, exactly as `fragfit fit` runs it
/// (fit::fit_dataset with the table's detection limit): one dataset per velocity at and above
/// v_c (masses m/M0 of their own impact), and those pooled. `csv` holds fit::csv_header()
/// and csv_rows of every dataset, `report` the readable blocks. available = false (and
/// nothing else set) when fragkit was built without the fit module.
struct MassFits {
  bool available = false;
  std::vector<MassFitRow> rows;
  std::string csv, report;
};
MassFits fit_mass_distributions(const SweepFile& f, const CriticalVelocity& vc, const AnalysisParams& p);

/// What analyze wrote.
struct AnalysisReport {
  std::vector<std::filesystem::path> files;  ///< tables and plots written
  SweepAggregates aggregates;                ///< recomputed from the fragments (per-impact M0)
  MassFits fits;                             ///< the F(m) exponent fits
  std::string fit_status;                    ///< one line: pooled tau or why no fit was made
  std::vector<std::string> warnings;         ///< e.g. impacts that stopped at max_time (not relaxed)
};

/// Reads SWEEP.h5 and writes into out_dir (created if missing), each file atomically:
///   largest_fragments.csv   v0, v0/v_c, realizations, <M_max>/M0 and <M_2nd>/M0 with errors
///   critical_velocity.csv   v_c, its bootstrap error, at_edge, resamples
///   phi_distribution.csv    per velocity and bin: P(Phi) [1/degree]
///   mass_distribution.csv   per velocity and bin: F(m)
///   impacts.csv             per impact: name, v0, realization, seed, steps, wall time, stop
///                           reason, energy error, fragments, M_max/M0, M_2nd/M0
///   mass_fits.csv, mass_fits.txt   F(m) exponents (fit_mass_distributions), with fits = true
///   largest_fragments.{png,svg}, largest_fragments_scaled.{png,svg} (against v0/v_c),
///   phi_distribution.{png,svg}, mass_distribution.{png,svg}   with plots = true
/// Tables are written before the plots; with plots = true and no gnuplot on PATH, throws
/// fragkit::Error (output) saying so after the tables are written.
AnalysisReport analyze_sweep(const std::filesystem::path& sweep_file, const std::filesystem::path& out_dir,
                             const AnalysisParams& params);

}  // namespace fragkit::sim
