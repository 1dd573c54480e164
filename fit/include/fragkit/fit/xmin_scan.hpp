// Choice of xmin by minimising the Kolmogorov-Smirnov distance (Clauset, Shalizi & Newman,
// SIAM Rev. 51, 661 (2009), Sec. 3.3, Eq. (3.9)) over every distinct value as a candidate,
// never below the detection limit, with a minimum tail size and a guard against xmin
// sitting just below a hard upper cutoff. No cap on the range, no grid.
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
  /// true (default): the same candidates, searched with exact shortcuts: the KS sum of a
  /// candidate stops once it exceeds the best distance so far (it cannot win), candidates
  /// are visited coarse-to-fine so a good one is found early, the tail sums come from
  /// suffix sums and the cutoff fits start from the neighbouring candidate's optimum (its
  /// likelihood is convex). false: every candidate fitted from scratch with its full KS
  /// distance (the reference; tests check both give the same xmin).
  bool prune = true;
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

/// Scans xmin for model m: every occupied distinct value >= xmin_floor that leaves at least
/// effective_min_tail points (and 2 distinct values) in the tail is a candidate; the one
/// with the smallest KS distance wins (the smallest xmin on a tie). The pure power law skips
/// candidates that fail the upper-end guard.
ScanResult scan_xmin(const Sample& s, Model m, const ScanOptions& o);

/// ln P(all n_tail draws from the fitted pure law <= largest) = n ln(1 - (largest/xmin)^(1-tau)).
/// Very negative: the data stop far below where a pure power law would reach (hard cutoff).
double upper_end_log_p(const ModelFit& pure, double largest);

}  // namespace fragkit::fit
