// Log-binned F(m), normalised by bin width and sample size as papers plot it, and the
// weighted least-squares slope over a range: the number the literature quotes. Offered for
// comparison; it depends on the binning and its error bar is too small (see docs/fitting.md §1).
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "fragkit/fit/sample.hpp"

namespace fragkit::fit {

/// F(m) on logarithmic bins.
struct BinnedDistribution {
  std::vector<double> lo, hi;   ///< bin edges [unit of x]
  std::vector<double> center;   ///< geometric bin centre sqrt(lo hi) [unit of x]
  std::vector<double> count;    ///< points in the bin
  std::vector<double> density;  ///< count / (n_total * (hi - lo)) [1/unit of x]
  double n_total = 0;           ///< sample size used for the normalisation
};

/// Bins the points >= x_low (0 = from the smallest) with `bins_per_decade` bins per decade
/// (gsl_histogram); normalised by the whole sample size s.total. Throws fragkit::Error
/// (parameter) when bins_per_decade is not in (0, 1000].
BinnedDistribution log_binned(const Sample& s, double bins_per_decade = 5, double x_low = 0);

/// Weighted least-squares fit ln F = c - tau ln m (gsl_fit_wlinear, weights = counts, i.e.
/// Poisson variance of ln F) over bins whose centre lies in [x_low, x_high] and that hold at
/// least min_count points.
struct BinnedFit {
  bool ok = false;
  std::string message;                                        ///< why not ok
  double tau = std::numeric_limits<double>::quiet_NaN();      ///< minus the slope [1]
  double tau_err = std::numeric_limits<double>::quiet_NaN();  ///< least-squares standard error [1]
  double intercept = 0;                                       ///< c: F(m) = e^c m^-tau
  double x_low = 0, x_high = 0;                               ///< range used [unit of x]
  std::size_t bins = 0;                                       ///< bins used
  double seconds = 0;                                         ///< wall time [s]
};
BinnedFit fit_binned(const BinnedDistribution& b, double x_low, double x_high,
                     double min_count = 5);

}  // namespace fragkit::fit
