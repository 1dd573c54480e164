// The whole fit of one dataset as fragfit runs it: xmin/xmax choice, the three models,
// the tests between them, the choice of model (and why), bootstrap errors, goodness of fit
// and the binned literature slope.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fragkit/fit/alternatives.hpp"
#include "fragkit/fit/binned.hpp"
#include "fragkit/fit/bootstrap.hpp"
#include "fragkit/fit/model.hpp"
#include "fragkit/fit/xmin_scan.hpp"

namespace fragkit::fit {

/// Which models a fit reports.
enum class ModelChoice { auto_, powerlaw, truncated, cutoff, all };
/// Parses auto|powerlaw|truncated|cutoff|all; throws fragkit::Error naming FitOptions::model.
ModelChoice parse_model_choice(const std::string& s);

/// How the upper end of the truncated model is set.
enum class XmaxMode { auto_, none, value };

/// Everything `fragfit fit` can set. Defaults are safe.
struct FitOptions {
  ModelChoice model = ModelChoice::auto_;  ///< models reported; auto picks one by tests
  double xmin = 0;                         ///< fixed xmin [unit of x]; 0 = chosen by the KS scan
  /// auto: largest value (its MLE); none: no truncated model
  XmaxMode xmax_mode = XmaxMode::auto_;
  double xmax = 0;            ///< fixed upper end of the truncated model when xmax_mode = value
  std::size_t bootstrap = 0;  ///< resamples for the confidence interval (0 = none)
  std::size_t gof = std::numeric_limits<std::size_t>::max();  ///< goodness-of-fit resamples (max =
                                                              ///< same as bootstrap)
  std::uint64_t seed = 1;                                     ///< seed of all random draws
  unsigned threads = 2;                                       ///< bootstrap threads
  bool exclude_largest = false;  ///< drop the largest fragment (the residue below v_c)
  bool continuous = false;       ///< force the continuous models on integer data
  double detection_limit = 0;    ///< no xmin below this [unit of x] (from the table)
  double alpha = 0.05;           ///< significance level of the model-choice tests
  double bins_per_decade = 5;    ///< binning of F(m)
  ScanOptions scan;  ///< xmin scan settings (xmin_floor and xmax are set from the fields above)

  /// Throws fragkit::Error (parameter) "FitOptions::<field> = v. Violated constraint: ...".
  void validate() const;
};

/// Parses "auto" (returns 0) or a number > 0 for --xmin; throws naming FitOptions::xmin.
double parse_xmin(const std::string& s);
/// Parses "auto", "none" or a number > 0 for --xmax into o.xmax_mode / o.xmax.
void parse_xmax(const std::string& s, FitOptions& o);

/// Tests between the models on one dataset.
struct ModelTests {
  /// ln P(max this small | pure fit)
  double upper_log_p = std::numeric_limits<double>::quiet_NaN();
  NestedTest pure_vs_cutoff;  ///< nested LR test at the pure model's xmin
  /// on the truncated model's range (when the pure law does not apply)
  VuongTest truncated_vs_cutoff;
  VuongTest vs_lognormal;  ///< chosen model vs lognormal on its range (R > 0 favours the power law)
  VuongTest vs_stretched_exp;  ///< chosen model vs stretched exponential (Weibull) on its range
  VuongTest vs_exponential;    ///< chosen model vs exponential on its range
  /// Whether the curved alternative differs from a power law at all: both contain the power
  /// law as a limit (sigma -> inf, beta -> 0), so LR = 2 (lnL_alt - lnL_pl) against the power
  /// law on the same range (pure; bounded when the chosen model is truncated) has
  /// p = 1/2 P(chi^2_1 > LR) (Self & Liang 1987). Large p: the alternative is a power law there.
  NestedTest lognormal_vs_powerlaw;
  NestedTest stretched_exp_vs_powerlaw;
};

/// Result of fitting one dataset.
struct DatasetFit {
  std::string dataset;           ///< name (input file stem)
  double n = 0;                  ///< points fitted (after exclusions)
  bool discrete = false;         ///< discrete models used (integer / lattice data)
  double lattice_unit = 0;       ///< unit of the lattice when discrete
  std::vector<ModelFit> models;  ///< the models reported
  int chosen = -1;               ///< index into models of the chosen one (-1: none usable)
  std::string reason;            ///< why that model was chosen
  ModelTests tests;
  bool power_law_rejected = false;  ///< the data are not a (pure, truncated or cutoff) power law
  /// false when a curved alternative (lognormal, stretched exponential) fits the chosen
  /// model's range as well as the chosen model (Vuong undecided) and is significantly curved
  /// (lognormal_vs_powerlaw / stretched_exp_vs_powerlaw p < alpha): the data cannot tell the
  /// power law from it, so no exponent is established; caveat says which and the verdict
  /// gives tau only with it.
  bool exponent_established = true;
  std::string caveat;
  std::string verdict;  ///< one sentence: the chosen model, or why the power law is rejected
  BinnedDistribution binned;
  BinnedFit binned_fit;  ///< the literature slope over the chosen model's range
  std::vector<std::string> warnings;
  double seconds = 0;  ///< wall time of the whole dataset [s]

  const ModelFit* chosen_fit() const {
    return chosen >= 0 ? &models[static_cast<std::size_t>(chosen)] : nullptr;
  }
};

/// Fits one dataset (values: masses relative to m0, any order). Throws fragkit::Error only
/// for bad options or non-positive values; data that cannot be fitted give a DatasetFit
/// whose models are `unusable` with the reason.
DatasetFit fit_dataset(const std::vector<double>& values, const std::string& name,
                       const FitOptions& o);

/// Fits several datasets with one shared tau (pure power law above each one's own xmin,
/// closed form; truncated: Brent on the summed mean-log equations).
ModelFit fit_pooled(const std::vector<DatasetFit>& fits,
                    const std::vector<std::vector<double>>& values, Model m);

/// The readable table printed by fragfit (one block per dataset).
std::string format_report(const DatasetFit& f);

/// CSV header and rows: dataset,model,tau,tau_err,ci_low,ci_high,xmin,xmax,n_tail,ks,p_value,
/// seconds,chosen, then discrete,status,lambda,lambda_err,boot_err,n_boot,boot_seconds,
/// log_likelihood,message,tau_err_fisher,exponent_established. One row per model plus one
/// "binned_lsq" row (chosen 0). tau_err is the bootstrap standard error when n_boot > 1,
/// else the Fisher error; tau_err_fisher is always the Fisher error.
std::string csv_header();
std::string csv_rows(const DatasetFit& f);

}  // namespace fragkit::fit
