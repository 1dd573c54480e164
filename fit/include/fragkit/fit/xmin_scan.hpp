// Choice of xmin by minimising the Kolmogorov-Smirnov distance (Clauset et al. 2009, §3.3),
// never below the detection limit, with a minimum tail size and a guard against xmin
// sitting just below a hard upper cutoff. No cap on the range.
#pragma once

#include <cstddef>
#include <limits>
#include <string>

#include "fragkit/fit/model.hpp"
#include "fragkit/fit/sample.hpp"

namespace fragkit::fit {

/// How xmin candidates are chosen and judged.
struct ScanOptions {
  double xmin_floor = 0;      ///< no xmin below this: the source's detection limit [unit of x]
  std::size_t min_tail = 50;  ///< minimum points in the tail (max(10, n/2) when n < 2 min_tail)
  /// with at most this many candidates every distinct value is tried
  std::size_t exact_limit = 2000;
  /// above it: candidates whose tail sizes shrink by this ratio (log-spaced)
  double grid_ratio = 0.95;
  /// candidate cap for discrete models (each costs zeta sums)
  std::size_t discrete_candidates = 40;
  /// candidate cap for the cutoff model (2D fit + incomplete-gamma KS each)
  std::size_t cutoff_candidates = 24;
  /// Upper-end guard for the pure power law: a candidate is refused when the probability
  /// that n draws from the fitted law all stay below the observed largest value is < this.
  double upper_guard_p = 0.01;
  /// Upper end of the truncated model [unit of x]; inf = the largest value (its MLE).
  double xmax = std::numeric_limits<double>::infinity();

  /// Throws fragkit::Error (parameter) naming ScanOptions::<field> for a bad value.
  void validate() const;
};

/// Outcome of a scan.
struct ScanResult {
  bool found = false;
  double xmin = std::numeric_limits<double>::quiet_NaN();  ///< chosen xmin [unit of x]
  double ks = std::numeric_limits<double>::quiet_NaN();    ///< KS distance there
  std::size_t candidates = 0;                              ///< candidates tried
  std::size_t guarded = 0;  ///< candidates refused by the upper-end guard
  std::string why_not;      ///< reason when !found
};

/// The tail size actually required for a sample of n points.
std::size_t effective_min_tail(const ScanOptions& o, double n);

/// Scans xmin for model m: every candidate (or a log-spaced grid in tail size above
/// exact_limit, and at most discrete_candidates / cutoff_candidates for those fits); the
/// pure power law skips candidates that fail the upper-end guard.
ScanResult scan_xmin(const Sample& s, Model m, const ScanOptions& o);

/// ln P(all n_tail draws from the fitted pure law <= largest) = n ln(1 - (largest/xmin)^(1-tau)).
/// Very negative: the data stop far below where a pure power law would reach (hard cutoff).
double upper_end_log_p(const ModelFit& pure, double largest);

}  // namespace fragkit::fit
