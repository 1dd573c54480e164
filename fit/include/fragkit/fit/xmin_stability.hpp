// xmin-stability diagnostic: each model's tau at a ladder of fixed lower ends xmin, and a
// verdict per model: a plateau (tau does not depend on where the fit starts, within its
// errors: the exponent is determined) or a drift (it does: no single exponent describes
// the data above the reference xmin).
#pragma once

#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "fragkit/fit/model.hpp"
#include "fragkit/fit/sample.hpp"

namespace fragkit::fit {

/// Settings of the diagnostic. Defaults are safe.
struct StabilityOptions {
  /// Fixed lower ends [unit of x], strictly ascending; empty = xmin_ladder(unit, largest)
  /// with unit = the sample's lattice unit (the smallest value for continuous data).
  std::vector<double> xmins;
  std::vector<Model> models = {Model::powerlaw, Model::truncated, Model::cutoff};
  /// Reference xmin per model (same order as models) [unit of x], e.g. each model's scanned
  /// xmin; empty = the xmin_ref argument for every model.
  std::vector<double> xmin_refs;
  /// Unit of the ladder and of the xmin_unit column [unit of x]; 0 = the lattice unit, or the
  /// smallest value for continuous data.
  double unit = 0;
  std::size_t min_tail = 10;          ///< ladder rungs with fewer tail points are not fitted
  std::size_t verdict_min_tail = 50;  ///< rungs entering the verdict need this many tail points
  /// Drift when some rung's tau differs from the reference rung's by more than this many
  /// standard deviations of the difference (see StabilityRow::z).
  double drift_z = 3.0;

  /// Throws fragkit::Error (parameter) "StabilityOptions::<field> = v. Violated constraint: ...".
  void validate() const;
};

/// One model at one fixed xmin.
struct StabilityRow {
  Model model = Model::powerlaw;
  double xmin = 0;  ///< fixed lower end [unit of x]
  ModelFit fit;     ///< the fit there (truncated: xmax = the largest value)
  /// (tau - tau_ref) / sqrt(err^2 (1 - n_tail / n_ref)): the difference to the reference
  /// rung in units of its standard deviation for nested tails (Hausman, Econometrica 46,
  /// 1251 (1978): Var(est_sub - est_all) = Var(est_sub) - Var(est_all), with Var ∝ 1/n).
  /// NaN for the reference rung itself and for rungs outside the verdict.
  double z = std::numeric_limits<double>::quiet_NaN();
};

/// Verdict of one model.
enum class Stability { plateau, drift, undecided };
/// "plateau", "drift", "undecided".
const char* to_string(Stability s);

struct StabilityVerdict {
  Model model = Model::powerlaw;
  Stability verdict = Stability::undecided;
  double xmin_ref = std::numeric_limits<double>::quiet_NaN();  ///< reference rung [unit of x]
  double tau_ref = std::numeric_limits<double>::quiet_NaN();   ///< tau there [1]
  double tau_ref_err = std::numeric_limits<double>::quiet_NaN();
  double max_abs_z = std::numeric_limits<double>::quiet_NaN();    ///< largest |z| above it
  double xmin_at_max = std::numeric_limits<double>::quiet_NaN();  ///< the rung where it occurs
  /// smallest tau in the verdict's rungs
  double tau_low = std::numeric_limits<double>::quiet_NaN();
  double tau_high = std::numeric_limits<double>::quiet_NaN();  ///< largest tau in them
  std::size_t rungs = 0;  ///< usable rungs in the verdict (the reference included)
  std::string text;       ///< one sentence
};

/// The table of one dataset.
struct StabilityTable {
  std::string dataset;
  double unit = 1;                         ///< ladder unit [unit of x] (StabilityOptions::unit)
  bool discrete = false;                   ///< discrete estimators used
  std::vector<StabilityRow> rows;          ///< per model, rungs ascending
  std::vector<StabilityVerdict> verdicts;  ///< one per model, in options order

  /// The verdict of model m (nullptr when m was not in the options).
  const StabilityVerdict* verdict(Model m) const;
};

/// The rungs 1, 2, 3, 5, 8, 13, 20, 30, 50, 80, 100, 130, 200, ..., 800, 1000, 1300, ...
/// times `unit`, up to `largest` [unit of x].
std::vector<double> xmin_ladder(double unit, double largest);

/// Fits every model at every rung (rungs with fewer than min_tail points in the tail are left
/// out) and judges each model from `xmin_ref` upward: the reference rung is the first rung
/// >= xmin_ref * (1 - 1e-9) with a usable fit and at least verdict_min_tail points; every
/// later usable rung with at least verdict_min_tail points gets z. Plateau when all |z| <=
/// drift_z over at least three rungs, drift when some |z| > drift_z, otherwise undecided.
/// Throws fragkit::Error only for bad options.
StabilityTable xmin_stability(const Sample& s, const std::string& dataset, double xmin_ref,
                              const StabilityOptions& o = {});

/// CSV header and rows: dataset,model,xmin,xmin_unit,tau,tau_err,n_tail,ks,z,status,in_verdict.
/// xmin_unit = xmin / unit (particles for simulation tables in particles).
std::string stability_csv_header();
std::string stability_csv_rows(const StabilityTable& t);
/// Verdict lines: dataset,model,verdict,xmin_ref,tau_ref,tau_ref_err,max_abs_z,xmin_at_max,
/// tau_low,tau_high,rungs,text.
std::string stability_verdict_csv_header();
std::string stability_verdict_csv_rows(const StabilityTable& t);

/// gnuplot script (PNG via fragkit::gnuplot_png_terminal) of tau ± err against xmin (log
/// axis), one series per model, the reference rung marked; `output` is the image path the
/// script writes, `x_label` the axis title (e.g. "k_{min} [particles]").
std::string stability_gnuplot_script(const StabilityTable& t, const std::string& output,
                                     const std::string& x_label);

/// Writes dir/<stem>.gp and dir/<stem>.png (through fragkit::write_and_run_gnuplot: nothing
/// half-written). Returns the paths written (none when no rung has a usable fit). Throws
/// fragkit::Error (output) from `who` naming the image when gnuplot is missing or fails.
std::vector<std::filesystem::path> plot_xmin_stability(const StabilityTable& t,
                                                       const std::filesystem::path& dir,
                                                       const std::string& stem,
                                                       const std::string& x_label,
                                                       const std::string& who);

}  // namespace fragkit::fit
