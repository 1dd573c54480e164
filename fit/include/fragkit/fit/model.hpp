// The three model families fitted by fragfit and the result of one fit.
#pragma once

#include <cstddef>
#include <limits>
#include <string>

namespace fragkit::fit {

/// Density f(x) ∝ x^-tau on its range; `truncated` is bounded above by xmax, `cutoff`
/// carries an extra factor exp(-lambda x).
enum class Model { powerlaw, truncated, cutoff };

/// "powerlaw", "truncated", "cutoff".
const char* to_string(Model m);
/// Parses the names above; throws fragkit::Error (parameter) naming `owner`::model.
Model parse_model(const std::string& name, const char* owner);

/// Outcome of a fit. A fit that fails is a result with a status, never an exception.
enum class FitStatus {
  ok,              ///< estimate usable
  not_applicable,  ///< the model does not describe these data (message says why)
  unusable,        ///< the data cannot be fitted (too few points, all equal, ...)
  failed,          ///< the numerical method did not converge (message says why)
};
const char* to_string(FitStatus s);

/// Turns GSL's abort-on-error handler off (gsl_set_error_handler_off). Call once at program
/// start; the library checks every GSL status itself.
void disable_gsl_abort();

/// Result of fitting one model to one tail [xmin, xmax].
/// Log density of the fitted model: ln f(x) = -tau ln(x/xmin) - lambda x - log_norm
/// (continuous: f is a density in the unit of x; discrete: a probability for x = k u).
struct ModelFit {
  Model model = Model::powerlaw;
  bool discrete = false;  ///< discrete variant (Hurwitz-zeta normalisation) was used
  FitStatus status = FitStatus::unusable;
  std::string message;  ///< why the status is not ok; warnings otherwise (may be empty)

  double tau = std::numeric_limits<double>::quiet_NaN();  ///< exponent [1]
  /// Standard error of tau [1]: the bootstrap standard deviation (boot_err) when a bootstrap
  /// of the whole procedure ran (it includes the choice of xmin), else the Fisher error.
  double tau_err = std::numeric_limits<double>::quiet_NaN();
  /// analytic (Fisher) standard error [1]
  double tau_err_fisher = std::numeric_limits<double>::quiet_NaN();
  double lambda = 0;      ///< cutoff rate [1/unit of x] (cutoff model only)
  double lambda_err = 0;  ///< its Fisher standard error [1/unit of x]
  /// lower end of the fitted range [unit of x]
  double xmin = std::numeric_limits<double>::quiet_NaN();
  double xmax = std::numeric_limits<double>::infinity();  ///< upper end (inf unless truncated)
  double n_tail = 0;                                      ///< number of data points in [xmin, xmax]
  double log_norm = 0;  ///< normalisation constant in the log density above
  double log_likelihood = std::numeric_limits<double>::quiet_NaN();  ///< at the estimate
  /// Kolmogorov-Smirnov distance on the tail
  double ks = std::numeric_limits<double>::quiet_NaN();
  /// an estimate sits on a parameter bound (see message), not clamped silently
  bool at_bound = false;
  double seconds = 0;  ///< wall time of this fit (including the xmin scan) [s]

  // Bootstrap of the whole procedure (filled by bootstrap_ci / goodness_of_fit).
  double ci_low = std::numeric_limits<double>::quiet_NaN();   ///< 2.5 % percentile of tau
  double ci_high = std::numeric_limits<double>::quiet_NaN();  ///< 97.5 % percentile of tau
  /// bootstrap standard deviation of tau
  double boot_err = std::numeric_limits<double>::quiet_NaN();
  std::size_t n_boot = 0;   ///< bootstrap resamples that gave a usable fit
  double boot_seconds = 0;  ///< wall time of the bootstrap [s]
  /// goodness of fit (semi-parametric bootstrap)
  double p_value = std::numeric_limits<double>::quiet_NaN();
  std::size_t n_gof = 0;   ///< resamples behind p_value
  double gof_seconds = 0;  ///< wall time of the goodness-of-fit bootstrap [s]

  bool usable() const { return status == FitStatus::ok; }
  /// ln f(x) of the fitted model (x in the unit of the data, inside [xmin, xmax]).
  double log_density(double x) const;
};

}  // namespace fragkit::fit
