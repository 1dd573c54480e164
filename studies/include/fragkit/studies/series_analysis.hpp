// Analyses of a sweep file: <M_max>, <M_2nd> and v_c (paper Fig. 3a), the fragment mass
// distribution F(m) per velocity (Fig. 3b) and the distribution of the angle Phi between
// fragment velocities and the impact direction (Fig. 4), as CSV tables and gnuplot plots.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fragkit/studies/largest_fragments.hpp"
#include "fragkit/studies/sweep_file.hpp"
#include "fragkit/studies/tau_trend.hpp"

namespace fragkit::sim {

/// Mass variable of the F(m) exponent fits.
///  particles: k = n_particles of each fragment, discrete estimators on the lattice k = 1, 2, ...
///             (fit::Sample::lattice_unit = 1); xmin in particles.
///  mass:      m / M0 of its impact, continuous estimators, no xmin below one particle's mass
///             (the smallest particle of the sweep).
///  auto_:     particles when the fragment table has n_particles (every simulation table),
///             otherwise mass.
/// With radii uniform in r (1 +- s) a fragment's mass is k x the mean particle mass to within
/// a relative rms of about sqrt(3) s / sqrt(k) (8.7 % / sqrt(k) at s = 0.05; measured on the
/// N = 2000 sweeps by particle_mass_spread: 8.6 % at k = 1, 5.5 % at k = 2..9, 2 % at k >= 10),
/// so both variables order the fragments alike, but in m/M0 the small k are smeared into a
/// continuum that continuous estimators misread (the KS scan then starts above k ~ 4-7 or
/// sits inside the single-particle peak); the discrete estimators fit that lattice exactly.
enum class MassUnit { auto_, particles, mass };
/// "auto", "particles" or "mass".
const char* to_string(MassUnit u);
/// Parses "auto", "particles" or "mass"; throws fragkit::Error naming AnalysisParams::mass_unit.
MassUnit parse_mass_unit(const std::string& s);

/// Options of `fragsim analyze`.
struct AnalysisParams {
  int phi_bins = 18;             ///< bins of Phi over [0, 180] degrees
  int mass_bins_per_decade = 5;  ///< logarithmic bins of m/M0 for F(m)
  int min_particles = 1;         ///< fragments with fewer particles are left out of P(Phi)
  int bootstrap = 200;           ///< resamples for the error of v_c
  std::uint64_t seed = 1;        ///< bootstrap seed
  bool plots = true;             ///< run gnuplot for PNG + SVG plots
  bool fits = true;              ///< fit F(m) with the fit module's pipeline (when built with it)
  /// bootstrap resamples for the exponent's confidence interval (0: Fisher errors only)
  int fit_bootstrap = 0;
  bool fit_exclude_largest = false;      ///< leave each impact's largest fragment out of the fits
  MassUnit mass_unit = MassUnit::auto_;  ///< variable of the F(m) fits (see MassUnit)
  /// Smallest xmin the KS scan may choose [particles]: 2 leaves out the single-particle debris
  /// peak that traps the scan at k = 1 (tests/fit/test_fit_stability.cpp). In the mass unit
  /// the floor is (K - 1/2) x the mean particle mass / M0 (M0 / N of each impact, averaged),
  /// never below one particle's mass; without particle counts it is one particle's mass.
  int kmin_floor = 2;
  bool stability = true;  ///< xmin-stability tables (and plots with plots = true)

  /// Throws fragkit::Error (parameter) "AnalysisParams::<field> = ..." for phi_bins < 1 or
  /// > 3600, mass_bins_per_decade < 1 or > 100, min_particles < 1, bootstrap or fit_bootstrap < 0,
  /// kmin_floor < 1 or > 1000000.
  void validate() const;
};

/// One histogram bin of a per-velocity distribution.
struct HistogramBin {
  double velocity = 0;     ///< v0 [m/s]
  double lo = 0, hi = 0;   ///< bin edges (Phi: degrees; m: m/M0)
  double center = 0;       ///< arithmetic (Phi) or geometric (m) centre
  std::int64_t count = 0;  ///< fragments in the bin, over all realizations of v0
  double value = 0;  ///< P(Phi) [1/degree] (normalised to 1 over [0, 180]) or F(m) (see below)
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

/// How exactly a fragment's mass is k x the mean particle mass of its impact (M0 / particles):
/// relative deviations d = mass / (k M0 / N) - 1 in three classes of k.
struct ParticleMassSpread {
  struct Class {
    std::int64_t k_low = 0, k_high = 0;  ///< k range of the class (k_high = -1: no upper end)
    std::int64_t fragments = 0;          ///< fragments in it
    double rms = 0;                      ///< sqrt(mean d^2) [1]
    double max_abs = 0;                  ///< max |d| [1]
  };
  std::vector<Class> classes;  ///< k = 1, 2..9, >= 10
  bool available = false;      ///< false when the table has no n_particles column
  std::string text;            ///< one line for the report
};
/// Measures the spread over all fragments of the sweep.
ParticleMassSpread particle_mass_spread(const SweepFile& f);

/// The exponent fit of one F(m) dataset (a velocity, or all velocities >= v_c pooled).
struct MassFitRow {
  std::string dataset;          ///< "v075" or "at_and_above_vc"
  double velocity = 0;          ///< v0 [m/s]; 0 for the pooled dataset
  std::string model;            ///< chosen model ("powerlaw", "truncated", "cutoff") or "none"
  double tau = 0, tau_err = 0;  ///< exponent and its error [1] (NaN without a usable model)
  double xmin = 0;              ///< lower end of the fitted range [particles or m/M0, see unit]
  double n_tail = 0;            ///< fragments in the fitted range
  std::string verdict;          ///< the fit module's one-sentence verdict
  std::string unit;             ///< "particles" or "m/M0": the unit of xmin
  std::string stability;  ///< the chosen model's xmin-stability verdict: plateau, drift, undecided
                          ///< ("" if not run)
  std::string stability_text;  ///< its sentence
};

/// A per-dataset xmin-stability plot, drawn after the tables.
struct StabilityPlot {
  std::string stem;  ///< file stem, "xmin_stability_v250"
  std::function<std::string(const std::string& output)>
      script;  ///< gnuplot script writing `output`
};

/// F(m) fits (paper Fig. 3b) with the fit module's pipeline (fit::fit_dataset): one dataset
/// per velocity at and above v_c, and those pooled, in the variable of p.mass_unit (particles:
/// k = n_particles, discrete, scan floor p.kmin_floor; mass: m/M0 of its own impact, floor one
/// particle's mass or (kmin_floor - 1/2) mean particle masses). `csv` holds fit::csv_header()
/// and csv_rows of every dataset, `report` the readable blocks; with p.stability the
/// xmin-stability tables of fit/xmin_stability.hpp (reference: each model's scanned xmin).
/// available = false (and nothing else set) when fragkit was built without the fit module.
/// Throws fragkit::Error (data) for mass_unit = particles when the table has no n_particles.
struct MassFits {
  bool available = false;
  std::vector<MassFitRow> rows;
  std::string csv, report;
  std::string summary_csv;    ///< dataset, unit, floor, every model with its stability verdict
  std::string stability_csv;  ///< fit::stability_csv_header() + rows of every dataset
  std::string stability_verdicts_csv;  ///< fit::stability_verdict_csv_header() + rows
  std::vector<StabilityPlot> stability_plots;
  ParticleMassSpread spread;
  TauTrend trend;  ///< tau of the per-velocity datasets against v0 (fit_tau_trend)
};
MassFits fit_mass_distributions(const SweepFile& f, const CriticalVelocity& vc,
                                const AnalysisParams& p);

/// What analyze wrote.
struct AnalysisReport {
  std::vector<std::filesystem::path> files;  ///< tables and plots written
  SweepAggregates aggregates;                ///< recomputed from the fragments (per-impact M0)
  MassFits fits;                             ///< the F(m) exponent fits
  std::string fit_status;                    ///< one line: pooled tau or why no fit was made
  std::vector<std::string> warnings;  ///< e.g. impacts that stopped at max_time (not relaxed)
};

/// Reads SWEEP.h5 and writes into out_dir (created if missing), each file atomically:
///   largest_fragments.csv   v0, v0/v_c, realizations, <M_max>/M0 and <M_2nd>/M0 with errors
///   critical_velocity.csv   v_c, its bootstrap error, at_edge, resamples
///   phi_distribution.csv    per velocity and bin: P(Phi) [1/degree]
///   mass_distribution.csv   per velocity and bin: F(m)
///   impacts.csv             per impact: name, v0, realization, seed, steps, wall time, stop
///                           reason, energy error, fragments, M_max/M0, M_2nd/M0
///   mass_fits.csv, mass_fits.txt   F(m) exponents (fit_mass_distributions), with fits = true
///   tau_trend.csv           tau of each velocity at and above v_c against v0: weighted line
///   mass_fit_summary.csv    per dataset and model: unit, floor, tau, error, xmin, n_tail,
///                           chosen, xmin-stability verdict (fits and stability = true)
///   xmin_stability.csv, xmin_stability_verdicts.csv   tau of each model at fixed xmin =
///                           1, 2, 3, 5, 8, 13, 20, ... particles, and the verdicts
///   xmin_stability_<dataset>.{png,gp}   with plots = true as well
///   largest_fragments.{png,svg}, largest_fragments_scaled.{png,svg} (against v0/v_c),
///   phi_distribution.{png,svg}, mass_distribution.{png,svg}   with plots = true
/// Tables are written before the plots; with plots = true and no gnuplot on PATH, throws
/// fragkit::Error (output) saying so after the tables are written.
AnalysisReport analyze_sweep(const std::filesystem::path& sweep_file,
                             const std::filesystem::path& out_dir, const AnalysisParams& params);

}  // namespace fragkit::sim
