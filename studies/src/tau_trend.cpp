// Weighted straight-line fit of tau against v0 (tau_trend.hpp): the normal equations of
// weighted least squares (Press et al., Numerical Recipes, 3rd ed., §15.2).
#include "fragkit/studies/tau_trend.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace fragkit::sim {

TauTrend fit_tau_trend(const std::vector<TauPoint>& points, double v_c) {
  TauTrend t;
  const double nan = std::nan("");
  double s = 0, sx = 0, sy = 0;
  std::vector<TauPoint> used;
  for (const TauPoint& p : points)
    if (std::isfinite(p.velocity) && std::isfinite(p.tau) && std::isfinite(p.tau_err) &&
        p.tau_err > 0)
      used.push_back(p);
  t.n = static_cast<int>(used.size());
  for (const TauPoint& p : used) {
    const double w = 1.0 / (p.tau_err * p.tau_err);
    s += w, sx += w * p.velocity, sy += w * p.tau;
  }
  double stt = 0, b = 0;
  for (const TauPoint& p : used) {  // centred form, NR eq. 15.2.15-17
    const double u = (p.velocity - sx / s) / p.tau_err;
    stt += u * u;
    b += u * p.tau / p.tau_err;
  }
  if (t.n < 2 || !(stt > 0)) {
    t.slope = t.slope_err = t.intercept = t.chi2_per_dof = t.slope_per_vc = t.slope_per_vc_err =
        nan;
    t.text = fmt::format(
        "tau against v0: {} usable per-velocity exponents (2 at different speeds "
        "needed for a slope)",
        t.n);
    return t;
  }
  t.slope = b / stt;
  t.intercept = (sy - sx * t.slope) / s;
  double chi2 = 0;
  for (const TauPoint& p : used) {
    const double r = (p.tau - t.intercept - t.slope * p.velocity) / p.tau_err;
    chi2 += r * r;
  }
  t.chi2_per_dof = t.n > 2 ? chi2 / (t.n - 2) : nan;
  // the formal error, widened when the points scatter more than their errors say
  t.slope_err = std::sqrt(1.0 / stt) * (t.n > 2 ? std::sqrt(std::max(1.0, t.chi2_per_dof)) : 1.0);
  t.slope_per_vc = v_c > 0 ? t.slope * v_c : nan;
  t.slope_per_vc_err = v_c > 0 ? t.slope_err * v_c : nan;
  const double z = t.slope / t.slope_err;
  const char* verdict = std::abs(z) < 2.0 ? "consistent with no dependence on v0 (|z| < 2)"
                        : z > 0           ? "tau rises with v0"
                                          : "tau falls with v0";
  t.text = fmt::format(
      "tau against v0 ({} speeds, weighted line): slope {:.3g} +- {:.2g} per m/s{}, z = {:.2f}, "
      "chi2/dof {:.3g}: {}",
      t.n, t.slope, t.slope_err,
      v_c > 0 ? fmt::format(" ({:.3g} +- {:.2g} per v_c)", t.slope_per_vc, t.slope_per_vc_err)
              : std::string(),
      z, t.chi2_per_dof, verdict);
  return t;
}

std::string tau_trend_csv(const TauTrend& t) {
  return fmt::format(
      "n,slope_per_m_s,slope_err_per_m_s,intercept,chi2_per_dof,slope_per_vc,slope_per_vc_err\n"
      "{},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g}\n",
      t.n, t.slope, t.slope_err, t.intercept, t.chi2_per_dof, t.slope_per_vc, t.slope_per_vc_err);
}

}  // namespace fragkit::sim
