// Private: the model fits from the sums over a tail, so that the xmin scan can feed them
// suffix sums (O(1) per candidate) while the public fits sum over the sample themselves.
#pragma once

#include <cmath>
#include <cstddef>

#include "fragkit/fit/model.hpp"
#include "fragkit/fit/sample.hpp"
#include "numeric.hpp"

namespace fragkit::fit::detail {

/// Sums over the indices [lo, hi) of s (counts, ln x, (ln x)^2, x, occupied values).
RangeSums range_sums(const Sample& s, std::size_t lo, std::size_t hi);

/// A starting point for the cutoff fits: tau and ln(lambda xmin) of a nearby fit (NaN: none).
/// The negative log-likelihood is convex in (tau, lambda) (an exponential family), so the
/// profile in each parameter is unimodal and a bracket found from any start holds the
/// global minimum; without a start the full grid is searched.
struct CutoffStart {
  double tau = NAN, lmu = NAN;
};

/// Continuous bounded power law on [xmin, xmax] from the sums over that range (ks left NaN).
ModelFit fit_truncated_sums(const RangeSums& r, double xmin, double xmax);
/// Continuous cutoff power law on [xmin, inf) from the sums over the tail (ks left NaN).
ModelFit fit_cutoff_sums(const RangeSums& r, double xmin, const CutoffStart* start = nullptr);
/// Discrete pure (xmax = inf) or bounded (Model::truncated) power law, k = x / unit (ks NaN).
ModelFit fit_discrete_sums(const RangeSums& r, double unit, Model m, double xmin, double xmax);
/// Discrete cutoff power law on [xmin, inf) (ks left NaN).
ModelFit fit_cutoff_discrete_sums(const RangeSums& r, double unit, double xmin,
                                  const CutoffStart* start = nullptr);

/// CDF of a continuous fitted model at x in [xmin, xmax] (NaN if unavailable).
class ContinuousCdf {
 public:
  explicit ContinuousCdf(const ModelFit& f);
  double operator()(double x) const;

 private:
  const ModelFit& f;
  double L = 0, g0 = 0;  // ln(xmax/xmin) (truncated), Gamma(1 - tau, lambda xmin) (cutoff)
};

/// KS distance as ks_distance(s, f), but it may stop as soon as the running maximum exceeds
/// stop_above and return that partial value (> stop_above): the exact distance is then
/// larger still. Values <= stop_above are exact.
double ks_distance_below(const Sample& s, const ModelFit& f, double stop_above);

}  // namespace fragkit::fit::detail
