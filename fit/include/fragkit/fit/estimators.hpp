// Maximum-likelihood estimators at a given range [xmin, xmax] (no xmin search here; see
// xmin_scan.hpp). Continuous formulas: Clauset, Shalizi, Newman, SIAM Rev. 51, 661 (2009);
// bounded power law: Aban, Meerschaert, Panorska, JASA 101, 270 (2006).
#pragma once

#include "fragkit/fit/model.hpp"
#include "fragkit/fit/sample.hpp"

namespace fragkit::fit {

/// Pure power law f(x) = (tau-1)/xmin (x/xmin)^-tau on [xmin, inf): closed-form MLE
/// tau = 1 + n / sum ln(x/xmin), Fisher error (tau-1)/sqrt(n). Uses the points >= xmin.
/// compute_ks = false leaves ks NaN, for callers that already know it (the xmin scan).
ModelFit fit_powerlaw(const Sample& s, double xmin, bool compute_ks = true);

/// Power law bounded to [xmin, xmax], valid for any tau (including tau <= 1): Brent root of
/// mean ln x = E_tau[ln x]; Fisher error 1/sqrt(n V). Uses the points in [xmin, xmax].
ModelFit fit_truncated(const Sample& s, double xmin, double xmax, bool compute_ks = true);

/// Power law with exponential cutoff f(x) ∝ x^-tau exp(-lambda x) on [xmin, inf): 2D MLE
/// (Nelder-Mead in tau and ln(lambda xmin)); Fisher errors from n Cov(ln x, x).
/// lambda is bounded to lambda xmin in [1e-12, 500]; hitting a bound sets at_bound.
ModelFit fit_cutoff(const Sample& s, double xmin, bool compute_ks = true);

/// Discrete variants for k = x / s.lattice_unit (s.lattice_unit must be > 0):
/// p(k) = k^-tau / zeta(tau, kmin) (Hurwitz zeta), bounded p(k) on [kmin, kmax], and
/// p(k) ∝ k^-tau exp(-lambda k). xmin/xmax are in the unit of x, as above.
ModelFit fit_powerlaw_discrete(const Sample& s, double xmin, bool compute_ks = true);
ModelFit fit_truncated_discrete(const Sample& s, double xmin, double xmax, bool compute_ks = true);
ModelFit fit_cutoff_discrete(const Sample& s, double xmin, bool compute_ks = true);

/// Dispatches on model and on s.lattice_unit > 0 (discrete). xmax is used by `truncated` only.
/// compute_ks = false leaves ks NaN (every fit above takes the same flag).
ModelFit fit_model(const Sample& s, Model m, double xmin, double xmax, bool compute_ks = true);

/// Kolmogorov-Smirnov distance between the points of s in [f.xmin, f.xmax] and the fitted
/// model (continuous CDF, or the discrete CDF for discrete fits). NaN when f is not usable.
double ks_distance(const Sample& s, const ModelFit& f);

/// Sum over the points of s in [f.xmin, f.xmax] of ln f(x) (the log-likelihood).
double log_likelihood(const Sample& s, const ModelFit& f);

}  // namespace fragkit::fit
