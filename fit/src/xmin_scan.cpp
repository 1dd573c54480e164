#include "fragkit/fit/xmin_scan.hpp"

#include "fragkit/error.hpp"
#include "fragkit/fit/estimators.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fragkit::fit {

void ScanOptions::validate() const {
  const char* o = "ScanOptions";
  if (!(xmin_floor >= 0) || !std::isfinite(xmin_floor))
    throw Error::parameter(o, "xmin_floor", xmin_floor, "xmin_floor >= 0 and finite");
  if (min_tail < 2) throw Error::parameter(o, "min_tail", std::to_string(min_tail), "min_tail >= 2");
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

}  // namespace

ScanResult scan_xmin(const Sample& s, Model m, const ScanOptions& o) {
  ScanResult best;
  bool disc = s.lattice_unit > 0;
  double xmax = m == Model::truncated ? (std::isinf(o.xmax) ? s.value.back() : o.xmax) : INFINITY;
  std::size_t hi = upper_index(s, xmax);
  std::size_t limit = m == Model::cutoff ? (disc ? std::min<std::size_t>(o.cutoff_candidates, 10) : o.cutoff_candidates)
                      : disc ? o.discrete_candidates : o.exact_limit;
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
  for (std::size_t i : c) {
    ModelFit f = fit_model(s, m, s.value[i], xmax);
    ++best.candidates;
    if (!f.usable() || !std::isfinite(f.ks)) continue;
    if (m == Model::powerlaw && upper_end_log_p(f, s.value.back()) < std::log(o.upper_guard_p)) {
      ++best.guarded;
      continue;
    }
    if (!best.found || f.ks < best.ks) { best.found = true; best.ks = f.ks; best.xmin = s.value[i]; }
  }
  if (!best.found) {
    if (best.candidates == 0)
      best.why_not = fmt::format("no xmin candidate >= {:.6g} leaves {} points in the tail",
                                 o.xmin_floor, effective_min_tail(o, s.total));
    else if (best.guarded == best.candidates)
      best.why_not = fmt::format(
          "all {} candidate xmin fail the upper-end test: the data stop far below where a pure "
          "power law would reach (a hard upper cutoff)", best.candidates);
    else
      best.why_not = fmt::format("no usable fit among {} candidate xmin", best.candidates);
  }
  return best;
}

}  // namespace fragkit::fit
