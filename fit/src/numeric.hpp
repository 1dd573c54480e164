// Private numerical helpers of the fit library (not installed).
#pragma once

#include <bit>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace fragkit::fit::detail {

/// A number for a CSV cell: 10 significant digits, "" for NaN, "inf"/"-inf".
std::string csv_number(double v);
/// A text CSV cell: in double quotes, inner quotes doubled (RFC 4180).
std::string csv_quoted(const std::string& s);

/// Wall-clock stopwatch [s].
class Stopwatch {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

/// e^t for t <= 0, relative error below kExpNonpositiveRelError (0 below t = -708, where
/// e^t < 4e-308), branch-free so that loops over it vectorise. For screening only: a result
/// that decides anything is recomputed with std::exp/std::expm1.
inline double exp_nonpositive(double t) {
  t = t < -708.0 ? -708.0 : t;
  constexpr double kLog2e = 1.4426950408889634, kShift = 0x1.8p52;
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  const double kd = t * kLog2e + kShift;  // round(t / ln 2) in the low mantissa bits
  const std::int64_t k = std::bit_cast<std::int64_t>(kd) - std::bit_cast<std::int64_t>(kShift);
  const double kf = kd - kShift;
  const double r = (t - kf * kLn2Hi) - kf * kLn2Lo;  // |r| <= ln(2) / 2 (Cody-Waite)
  // Taylor series of e^r to degree 13 (the remainder is below 5e-18 relative for |r| <= 0.347),
  // by Estrin's scheme: a dependency chain of 5 multiply-adds instead of Horner's 13.
  constexpr double c[14] = {1.0,
                            1.0,
                            1.0 / 2,
                            1.0 / 6,
                            1.0 / 24,
                            1.0 / 120,
                            1.0 / 720,
                            1.0 / 5040,
                            1.0 / 40320,
                            1.0 / 362880,
                            1.0 / 3628800,
                            1.0 / 39916800,
                            1.0 / 479001600,
                            1.0 / 6227020800};
  const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const double q0 = (c[0] + c[1] * r) + (c[2] + c[3] * r) * r2;
  const double q1 = (c[4] + c[5] * r) + (c[6] + c[7] * r) * r2;
  const double q2 = (c[8] + c[9] * r) + (c[10] + c[11] * r) * r2;
  const double q3 = c[12] + c[13] * r;
  const double p = (q0 + q1 * r4) + (q2 + q3 * r4) * r8;
  return p * std::bit_cast<double>((k + 1023) << 52);
}
/// Bound on |exp_nonpositive(t) / e^t - 1| for -708 <= t <= 0 (measured: about 5e-16).
inline constexpr double kExpNonpositiveRelError = 4e-15;

/// ln of the integral of e^(s u) over u in [0, L] (L > 0), stable for all s.
double log_int_exp(double s, double L);
/// Mean of u under the density ∝ e^(s u) on [0, L]: L/2 (1 + coth(s L/2)) - 1/s.
double mean_u_bounded(double s, double L);
/// Variance of u under the same density: 1/s^2 - L^2 / (4 sinh^2(s L / 2)), L^2/12 at s = 0.
double var_u_bounded(double s, double L);
/// CDF of u under the same density at u in [0, L].
double cdf_u_bounded(double s, double u, double L);

/// Upper incomplete gamma Γ(a, x) for any real a and x > 0; NaN on failure. GSL's
/// gsl_sf_gamma_inc loses all accuracy for -1 < a < 0 at small x (e.g. Γ(-0.3, 1e-12)),
/// so for x < 1 and a <= 0 the recurrence Γ(a, x) = (Γ(a+1, x) - x^a e^-x) / a is used
/// from a + k in (0, 1], which is stable there; GSL for x >= 1 or a > 0.
double gamma_upper(double a, double x);

/// Brent root of f on [lo, hi] (f(lo), f(hi) of opposite sign) with GSL; returns false
/// when GSL reports a failure.
bool brent_root(const std::function<double(double)>& f, double lo, double hi, double& root);
/// Brent minimum of f on [lo, hi] starting from a guess in between; false on failure.
bool brent_min(const std::function<double(double)>& f, double lo, double guess, double hi,
               double& xmin);
/// Minimum of f on [lo, hi]: a grid of n + 1 points, then Brent around the best one.
/// `edge` is set when the minimum is at an end of the interval (a bound was hit).
/// Returns false when f is not finite anywhere on the grid.
bool minimize_grid(const std::function<double(double)>& f, double lo, double hi, int n, double& x,
                   bool& edge);
/// Minimum of a unimodal f on [lo, hi] from a start x0: steps of h, doubling, downhill until f
/// rises, then Brent inside that bracket. `edge` is set when the minimum is at lo or hi.
/// Returns false (the caller falls back to minimize_grid) when f is not finite at x0 or
/// rises on both sides of x0 by less than its own noise allows a direction.
bool minimize_from(const std::function<double(double)>& f, double lo, double hi, double x0,
                   double h, double& x, bool& edge);
/// Nelder-Mead minimum of f in 2D from (x0, y0) with initial steps (dx, dy); false when
/// not converged. `iterations` returns the number of iterations used.
bool nelder_mead_2d(const std::function<double(double, double)>& f, double& x, double& y, double dx,
                    double dy, int& iterations);

/// Sum over indices [lo, hi) of a sample's counts, counts*ln x, counts*x.
struct RangeSums {
  double n = 0;              ///< number of points
  double sum_log = 0;        ///< Σ ln x
  double sum_log2 = 0;       ///< Σ (ln x)^2
  double sum_x = 0;          ///< Σ x
  std::size_t distinct = 0;  ///< occupied distinct values
};

}  // namespace fragkit::fit::detail
