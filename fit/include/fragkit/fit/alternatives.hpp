// Alternatives to the power law on the same range, and the likelihood-ratio tests between
// models: Vuong (1989) for non-nested pairs, the boundary-corrected chi-square for the
// nested pure-vs-cutoff pair (Self & Liang 1987).
#pragma once

#include <functional>
#include <string>

#include "fragkit/fit/model.hpp"
#include "fragkit/fit/sample.hpp"

namespace fragkit::fit {

/// Lognormal restricted to [xmin, xmax] (xmax may be inf), fitted by maximum likelihood.
/// For lattice data (unit > 0) it is discretised: p(k) ∝ Phi(z(k+1/2)) - Phi(z(k-1/2)) over
/// the integers k = x/unit in range, z(y) = (ln(y unit) - mu)/sigma.
struct LognormalFit {
  bool ok = false;
  double unit = 0;  ///< lattice unit (0: continuous); log_density is then a log probability
  double mu = 0, sigma = 0;   ///< parameters of ln x [1]
  double xmin = 0, xmax = 0;  ///< range [unit of x]
  double log_norm = 0;        ///< ln p(x) = -ln x - (ln x - mu)^2 / (2 sigma^2) - log_norm
  double log_density(double x) const;
};
/// Exponential p(x) ∝ exp(-rate x), rate > 0, restricted to [xmin, xmax]; for lattice data
/// the geometric law p(k) ∝ exp(-rate unit k) over the integers in range.
struct ExponentialFit {
  bool ok = false;
  double unit = 0;  ///< lattice unit (0: continuous); log_density is then a log probability
  double rate = 0;  ///< [1/unit of x]
  double xmin = 0, xmax = 0;  ///< range [unit of x]
  double log_norm = 0;        ///< ln p(x) = -rate x - log_norm
  double log_density(double x) const;
};

/// Stretched exponential (Weibull) restricted to [xmin, xmax] (xmax may be inf):
/// p(x) ∝ x^(beta-1) exp(-(x/scale)^beta), i.e. Clauset, Shalizi & Newman, SIAM Rev. 51, 661
/// (2009), Table 2.1 with lambda = scale^-beta. For lattice data (unit > 0) it is discretised
/// as the lognormal: p(k) ∝ S((k-1/2) unit) - S((k+1/2) unit), S(x) = exp(-(x/scale)^beta).
struct StretchedExpFit {
  bool ok = false;
  double unit = 0;   ///< lattice unit (0: continuous); log_density is then a log probability
  double beta = 0;   ///< stretching exponent [1]
  double scale = 0;  ///< [unit of x]
  double xmin = 0, xmax = 0;  ///< range [unit of x]
  double log_norm = 0;        ///< ln of the normalisation on [xmin, xmax]
  double log_density(double x) const;
};

LognormalFit fit_lognormal(const Sample& s, double xmin, double xmax);
StretchedExpFit fit_stretched_exp(const Sample& s, double xmin, double xmax);
ExponentialFit fit_exponential(const Sample& s, double xmin, double xmax);

/// Vuong's test on the points in [xmin, xmax]: R = Σ (ln p1 - ln p2), R > 0 favours model 1;
/// p = erfc(|R| / sqrt(2 n s^2)) is the probability of |R| this large if both fit equally.
struct VuongTest {
  bool ok = false;
  double R = 0;         ///< log-likelihood ratio
  double p = 1;         ///< two-sided significance
  double n = 0;         ///< points compared
  std::string against;  ///< name of model 2
};
VuongTest vuong_test(const Sample& s, double xmin, double xmax,
                     const std::function<double(double)>& log_p1,
                     const std::function<double(double)>& log_p2, std::string against);

/// Nested pure (lambda = 0) vs cutoff on the same tail: LR = 2 (lnL_cutoff - lnL_pure) and,
/// since lambda = 0 is on the boundary, p = 1/2 P(chi^2_1 > LR).
struct NestedTest {
  bool ok = false;
  double lr = 0;  ///< likelihood-ratio statistic
  double p = 1;   ///< significance of the cutoff
};
NestedTest nested_cutoff_test(const ModelFit& pure, const ModelFit& cutoff);

}  // namespace fragkit::fit
