// Does the exponent depend on the impact speed? A weighted straight line through the
// per-velocity exponents of a sweep (the letter: tau of bending & healing is independent of v0).
#pragma once

#include <string>
#include <vector>

namespace fragkit::sim {

/// One per-velocity exponent: v0 [m/s], tau and its error [1].
struct TauPoint {
  double velocity = 0, tau = 0, tau_err = 0;
};

/// tau = a + b v0 fitted by weighted least squares (weights 1/tau_err^2).
struct TauTrend {
  int n = 0;                    ///< points used (finite tau, tau_err > 0)
  double slope = 0;             ///< b [1/(m/s)]; NaN with fewer than 2 points
  double slope_err = 0;         ///< its standard error [1/(m/s)], scaled by sqrt(chi2/dof) when > 1
  double intercept = 0;         ///< a [1]
  double chi2_per_dof = 0;      ///< of the line; NaN with 2 points
  double slope_per_vc = 0;      ///< b v_c: the change of tau per v_c of speed [1]
  double slope_per_vc_err = 0;  ///< its error [1]
  std::string text;             ///< one sentence: the slope, its significance and the verdict
};

/// Fits the points (any order). v_c [m/s] scales the slope per v_c (NaN if v_c is not > 0).
TauTrend fit_tau_trend(const std::vector<TauPoint>& points, double v_c);

/// "n,slope_per_m_s,slope_err_per_m_s,intercept,chi2_per_dof,slope_per_vc,slope_per_vc_err"
/// and one row.
std::string tau_trend_csv(const TauTrend& t);

}  // namespace fragkit::sim
