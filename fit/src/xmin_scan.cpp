#include "fragkit/fit/xmin_scan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fragkit/error.hpp"
#include "fragkit/fit/estimators.hpp"

namespace fragkit::fit {

void ScanOptions::validate() const {
  const char* o = "ScanOptions";
  if (!(xmin_floor >= 0) || !std::isfinite(xmin_floor))
    throw Error::parameter(o, "xmin_floor", xmin_floor, "xmin_floor >= 0 and finite");
  if (min_tail < 2)
    throw Error::parameter(o, "min_tail", std::to_string(min_tail), "min_tail >= 2");
  if (!(grid_ratio > 0 && grid_ratio < 1))
    throw Error::parameter(o, "grid_ratio", grid_ratio, "0 < grid_ratio < 1");
  if (!(upper_guard_p >= 0 && upper_guard_p < 1))
    throw Error::parameter(o, "upper_guard_p", upper_guard_p, "0 <= upper_guard_p < 1");
  if (!(xmax > 0)) throw Error::parameter(o, "xmax", xmax, "xmax > 0 (inf = largest value)");
}

std::size_t effective_min_tail(const ScanOptions& o, double n) {
  if (n >= 2.0 * static_cast<double>(o.min_tail)) return o.min_tail;
  return std::max<std::size_t>(10, static_cast<std::size_t>(n / 2));
}

double upper_end_log_p(const ModelFit& pure, double largest) {
  double surv = std::exp((1 - pure.tau) * std::log(largest / pure.xmin));  // P(X > largest)
  return pure.n_tail * std::log1p(-surv);
}

namespace {

// Candidate indices: occupied distinct values >= floor whose tail (up to hi) has at least
// min_tail points; all of them up to `limit`, else a grid with tail sizes shrinking by `ratio`.
std::vector<std::size_t> candidates(const Sample& s, std::size_t hi, const ScanOptions& o,
                                    std::size_t limit) {
  std::vector<double> tail(hi + 1, 0);
  for (std::size_t i = hi; i-- > 0;) tail[i] = tail[i + 1] + s.count[i];
  double need = static_cast<double>(effective_min_tail(o, s.total));
  std::vector<std::size_t> all;
  for (std::size_t i = lower_index(s, o.xmin_floor); i < hi; ++i)
    if (s.count[i] > 0 && tail[i] >= need && i + 1 < hi) all.push_back(i);
  if (all.size() <= limit) return all;
  std::vector<std::size_t> grid;
  double target = tail[all.front()];
  for (std::size_t i : all) {
    if (tail[i] <= target) {
      grid.push_back(i);
      target = tail[i] * o.grid_ratio;
    }
  }
  return grid;
}

ScanResult finish(ScanResult best, const Sample& s, const ScanOptions& o) {
  if (!best.found) {
    if (best.candidates == 0)
      best.why_not = fmt::format("no xmin candidate >= {:.6g} leaves {} points in the tail",
                                 o.xmin_floor, effective_min_tail(o, s.total));
    else if (best.guarded == best.candidates)
      best.why_not = fmt::format(
          "all {} candidate xmin fail the upper-end test: the data stop far below where a pure "
          "power law would reach (a hard upper cutoff)",
          best.candidates);
    else
      best.why_not = fmt::format("no usable fit among {} candidate xmin", best.candidates);
  }
  return best;
}

// Continuous pure power law: tau at each candidate in O(1) from suffix sums of counts and
// of counts * ln x (one pass after the sort), then the KS distance in one pass over the tail.
ScanResult scan_pure_fast(const Sample& s, const std::vector<std::size_t>& cand,
                          const ScanOptions& o) {
  ScanResult best;
  const std::size_t D = s.distinct();
  std::vector<double> sn(D + 1, 0), sl(D + 1, 0);
  for (std::size_t i = D; i-- > 0;) {
    sn[i] = sn[i + 1] + s.count[i];
    sl[i] = sl[i + 1] + s.count[i] * s.log_value[i];
  }
  const double log_guard = std::log(o.upper_guard_p), lmax = s.log_value.back();
  // Order: a stride pass over the candidates, then the rest outward from the best one, so
  // that the early exit below prunes most candidates. Every candidate is still considered:
  // the minimum is the same as in plain order.
  std::vector<std::size_t> order;
  const std::size_t nc = cand.size(), stride = std::max<std::size_t>(1, nc / 32);
  std::vector<char> done(nc, 0);
  for (std::size_t k = 0; k < nc; k += stride) {
    order.push_back(k);
    done[k] = 1;
  }
  std::size_t stride_end = order.size(), centre = 0;
  std::vector<std::size_t> rest;
  for (std::size_t k = 0; k < nc; ++k)
    if (!done[k]) rest.push_back(k);
  std::size_t best_k = 0;
  for (std::size_t q = 0; q < order.size() || !rest.empty(); ++q) {
    if (q == stride_end) {  // stride pass finished: sort the rest by distance from the best
      centre = best_k;
      std::sort(rest.begin(), rest.end(), [centre](std::size_t a, std::size_t b) {
        return (a > centre ? a - centre : centre - a) < (b > centre ? b - centre : centre - b);
      });
      order.insert(order.end(), rest.begin(), rest.end());
      rest.clear();
    }
    if (q >= order.size()) break;
    std::size_t k = order[q], i = cand[k];
    ++best.candidates;
    double m = sn[i], lx = s.log_value[i];
    double sum_rel = sl[i] - m * lx;
    if (!(sum_rel > 0) || m < 2) continue;
    double tau = 1 + m / sum_rel;  // Clauset et al. (2009) Eq. (3.1)
    double a = 1 - tau;
    if (m * std::log1p(-std::exp(a * (lmax - lx))) < log_guard) {
      ++best.guarded;
      continue;
    }
    double cum = 0, d = 0, inv = 1 / m;
    for (std::size_t j = i; j < D; ++j) {
      double w = s.count[j];
      if (w == 0) continue;
      double F = 1 - std::exp(a * (s.log_value[j] - lx));
      d = std::max(d, std::abs(cum * inv - F));
      cum += w;
      d = std::max(d, std::abs(cum * inv - F));
      if (best.found && d >= best.ks) break;  // cannot beat the best candidate any more
    }
    if (!best.found || d < best.ks || (d == best.ks && s.value[i] < best.xmin)) {
      best.found = true;
      best.ks = d;
      best.xmin = s.value[i];
      best_k = k;
    }
  }
  return finish(best, s, o);
}

}  // namespace

ScanResult scan_xmin(const Sample& s, Model m, const ScanOptions& o) {
  ScanResult best;
  bool disc = s.lattice_unit > 0;
  double xmax = m == Model::truncated ? (std::isinf(o.xmax) ? s.value.back() : o.xmax) : INFINITY;
  std::size_t hi = upper_index(s, xmax);
  std::size_t limit = m == Model::cutoff ? (disc ? std::min<std::size_t>(o.cutoff_candidates, 10)
                                                 : o.cutoff_candidates)
                      : disc             ? o.discrete_candidates
                                         : o.exact_limit;
  ScanOptions g = o;
  if (m == Model::cutoff || disc) {
    // A log-spaced grid in tail size with about `limit` candidates between n and min_tail.
    double n = s.total;
    g.grid_ratio = std::min(o.grid_ratio,
                            std::pow(static_cast<double>(effective_min_tail(o, n)) / n,
                                     1.0 / static_cast<double>(std::max<std::size_t>(limit, 2))));
  }
  auto c = candidates(s, hi, g, limit);
  if (c.size() > limit && (m == Model::cutoff || disc)) c.resize(limit);
  if (m == Model::powerlaw && !disc) return scan_pure_fast(s, c, o);
  for (std::size_t i : c) {
    ModelFit f = fit_model(s, m, s.value[i], xmax);
    ++best.candidates;
    if (!f.usable() || !std::isfinite(f.ks)) continue;
    if (m == Model::powerlaw && upper_end_log_p(f, s.value.back()) < std::log(o.upper_guard_p)) {
      ++best.guarded;
      continue;
    }
    if (!best.found || f.ks < best.ks) {
      best.found = true;
      best.ks = f.ks;
      best.xmin = s.value[i];
    }
  }
  return finish(best, s, o);
}

}  // namespace fragkit::fit
