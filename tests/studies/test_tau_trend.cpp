// tau against v0 (tau_trend.hpp): the weighted line through exact and scattered points.
#include <catch2/catch.hpp>
#include <cmath>

#include "fragkit/studies/tau_trend.hpp"

using namespace fragkit::sim;

TEST_CASE("tau trend: points on a line give its slope, and the analytic error", "[studies][tau]") {
  // tau = 1.2 + 0.004 v0 at 50, 100, 150, 200 m/s, equal errors 0.05: sigma_b = sigma/sqrt(Sxx)
  std::vector<TauPoint> pts;
  for (double v : {200.0, 50.0, 150.0, 100.0}) pts.push_back({v, 1.2 + 0.004 * v, 0.05});
  const TauTrend t = fit_tau_trend(pts, 70.0);
  CHECK(t.n == 4);
  CHECK(t.slope == Approx(0.004).epsilon(1e-12));
  CHECK(t.intercept == Approx(1.2).epsilon(1e-12));
  const double sxx = 2 * 75.0 * 75.0 + 2 * 25.0 * 25.0;                // about the mean 125 m/s
  CHECK(t.slope_err == Approx(0.05 / std::sqrt(sxx)).epsilon(1e-12));  // chi2 = 0: not widened
  CHECK(t.slope_per_vc == Approx(0.28).epsilon(1e-12));
  CHECK(t.chi2_per_dof == Approx(0.0).margin(1e-20));
  CHECK(t.text.find("tau rises with v0") != std::string::npos);
}

TEST_CASE("tau trend: a flat set is consistent with no dependence, scatter widens the error",
          "[studies][tau]") {
  // +-0.1 about 1.25 with errors 0.05: chi2/dof > 1 scales the formal error up
  const std::vector<TauPoint> pts = {
      {50, 1.35, 0.05}, {100, 1.15, 0.05}, {150, 1.35, 0.05}, {200, 1.15, 0.05}};
  const TauTrend t = fit_tau_trend(pts, 0.0);
  CHECK(t.chi2_per_dof > 1.0);
  const double sxx = 2 * 75.0 * 75.0 + 2 * 25.0 * 25.0;
  CHECK(t.slope_err == Approx(0.05 / std::sqrt(sxx) * std::sqrt(t.chi2_per_dof)).epsilon(1e-12));
  CHECK(std::abs(t.slope / t.slope_err) < 2.0);
  CHECK(t.text.find("consistent with no dependence") != std::string::npos);
  CHECK(std::isnan(t.slope_per_vc));  // no v_c given
}

TEST_CASE("tau trend: unusable points are left out, one speed gives no slope, said so",
          "[studies][tau]") {
  const std::vector<TauPoint> pts = {{50, 1.3, 0.05}, {100, std::nan(""), 0.05}, {150, 1.2, 0.0}};
  const TauTrend t = fit_tau_trend(pts, 70.0);
  CHECK(t.n == 1);
  CHECK(std::isnan(t.slope));
  CHECK(t.text.find("needed for a slope") != std::string::npos);
}
