#include "fragkit/fit/xmin_scan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fit_core.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fit/estimators.hpp"

namespace fragkit::fit {

void ScanOptions::validate() const {
  const char* o = "ScanOptions";
  if (!(xmin_floor >= 0) || !std::isfinite(xmin_floor))
    throw Error::parameter(o, "xmin_floor", xmin_floor, "xmin_floor >= 0 and finite");
  if (min_tail < 2)
    throw Error::parameter(o, "min_tail", std::to_string(min_tail), "min_tail >= 2");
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

// Candidate indices: every occupied distinct value >= floor whose tail (up to hi) has at
// least min_tail points and one more distinct value above it.
std::vector<std::size_t> candidates(const Sample& s, std::size_t hi, const ScanOptions& o) {
  std::vector<double> tail(hi + 1, 0);
  for (std::size_t i = hi; i-- > 0;) tail[i] = tail[i + 1] + s.count[i];
  double need = static_cast<double>(effective_min_tail(o, s.total));
  std::vector<std::size_t> all;
  for (std::size_t i = lower_index(s, o.xmin_floor); i < hi; ++i)
    if (s.count[i] > 0 && tail[i] >= need && i + 1 < hi) all.push_back(i);
  return all;
}

// Visits the candidates 0..nc-1 coarse to fine: every stride-th one, then the rest by their
// distance from the best so far (best_k, updated by visit; below before above on a tie), so
// that the KS sums of most candidates stop early. Every candidate is visited once: the order
// does not change the minimum.
template <class Visit>
void coarse_to_fine(std::size_t nc, const std::size_t& best_k, Visit visit) {
  if (nc == 0) return;  // (nc - 1 below would wrap around)
  const std::size_t stride = std::max<std::size_t>(1, nc / 32);
  for (std::size_t k = 0; k < nc; k += stride) visit(k);
  const std::size_t c = best_k;
  auto rest = [stride](std::size_t k) { return k % stride != 0; };
  if (rest(c)) visit(c);
  for (std::size_t d = 1; d <= std::max(c, nc - 1 - c); ++d) {
    if (d <= c && rest(c - d)) visit(c - d);
    if (c + d < nc && rest(c + d)) visit(c + d);
  }
}

// Keeps the smallest KS distance, the smallest xmin on a tie (as a plain ascending scan).
bool better(const ScanResult& best, double d, double xmin) {
  return !best.found || d < best.ks || (d == best.ks && xmin < best.xmin);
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

// Continuous pure power law on the occupied values only (a resample leaves about a third of
// the distinct values empty): ln x, the tail count T[q] and the tail sum of ln x from the
// q-th occupied value on. One per thread, reused: a bootstrap scans thousands of resamples.
struct OccupiedTail {
  std::vector<double> lv, T, sum_log;  // T and sum_log have one more entry, 0 at the end
  std::vector<std::size_t> at;         // index in the sample -> q (occupied values only)
  std::vector<double> block_top;       // scratch of pure_ks
  void load(const Sample& s) {
    lv.clear();
    T.clear();
    at.assign(s.distinct(), 0);
    for (std::size_t i = 0; i < s.distinct(); ++i)
      if (s.count[i] > 0) {
        at[i] = lv.size();
        lv.push_back(s.log_value[i]);
        T.push_back(s.count[i]);
      }
    T.push_back(0);
    sum_log.assign(T.size(), 0);
    double sl = 0;  // summed from the top, as the sums over the full sample
    for (std::size_t q = lv.size(); q-- > 0;) {
      sl += T[q] * lv[q];
      sum_log[q] = sl;
      T[q] += T[q + 1];
    }
  }
};

// The KS distance of the pure law (tau = 1 - a) fitted above the occupied value p0: the
// largest |S - P| just below and at each value, P = 1 - (x/xmin)^(1-tau), S from the tail
// counts. Returns it exactly when it is <= stop; otherwise some value > stop. `arg` gets
// where the largest deviation seen is.
//
// Screened in blocks with exp_nonpositive (vectorised): a screened deviation above
// stop + kScreen proves the exact one above stop; otherwise every deviation whose screened
// value lies within 2 kScreen of the screened maximum is recomputed with std::expm1, the
// expression of the exact pass. Same result as an exact pass with an early exit.
double pure_ks(OccupiedTail& t, std::size_t p0, double a, double stop, std::size_t& arg) {
  constexpr double kScreen = 1e-12;  // >> |screened - exact| <= about 2e-15
  constexpr std::size_t kBlock = 64;
  const std::size_t P = t.lv.size();
  const double m = t.T[p0], inv = 1 / m, lx = t.lv[p0];
  const double* lv = t.lv.data();
  const double* T = t.T.data();
  auto exact = [&](std::size_t q) {
    const double F = -std::expm1(a * (lv[q] - lx));
    return std::max(std::abs((m - T[q]) * inv - F), std::abs((m - T[q + 1]) * inv - F));
  };
  // The screened deviation at q (branch-free, so the block loops vectorise).
  auto screened = [&](std::size_t q) {
    const double F = 1 - detail::exp_nonpositive(a * (lv[q] - lx));
    return std::max(std::abs((m - T[q]) * inv - F), std::abs((m - T[q + 1]) * inv - F));
  };
  // Deviations are >= 0, so their bit patterns order as they do: an integer maximum, which
  // vectorises where a floating-point one does not (NaN rules).
  std::vector<double>& block_top = t.block_top;
  block_top.clear();
  for (std::size_t q0 = p0; q0 < P; q0 += kBlock) {
    const std::size_t q1 = std::min(P, q0 + kBlock);
    std::int64_t top = 0;
    for (std::size_t q = q0; q < q1; ++q)
      top = std::max(top, std::bit_cast<std::int64_t>(screened(q)));
    block_top.push_back(std::bit_cast<double>(top));
    if (block_top.back() > stop + kScreen) {
      arg = q0;
      for (std::size_t q = q0; q < q1; ++q)
        if (screened(q) == block_top.back()) arg = q;
      return std::max(exact(arg), std::nextafter(stop, INFINITY));
    }
  }
  // Within reach of the best: the exact maximum over the blocks that may hold it.
  const double top = *std::max_element(block_top.begin(), block_top.end());
  double d = 0;
  arg = p0;
  for (std::size_t b = 0; b < block_top.size(); ++b) {
    if (block_top[b] < top - 2 * kScreen) continue;
    for (std::size_t q = p0 + b * kBlock, q1 = std::min(P, q + kBlock); q < q1; ++q)
      if (screened(q) >= top - 2 * kScreen) {
        const double e = exact(q);
        if (e > d) {
          d = e;
          arg = q;
        }
      }
  }
  return d;
}

// Continuous pure power law: tau at each candidate in O(1) from suffix sums of counts and
// of counts * ln x; a lower bound of its KS distance in O(1) at the points where earlier
// candidates had their largest deviation (any point bounds the supremum from below); the
// full KS pass only for candidates that may still win, stopped once it exceeds the best.
ScanResult scan_pure_fast(const Sample& s, const std::vector<std::size_t>& cand,
                          const ScanOptions& o) {
  ScanResult best;
  thread_local OccupiedTail t;
  t.load(s);
  const double log_guard = std::log(o.upper_guard_p), lmax = s.log_value.back();
  constexpr double kScreen = 1e-12;
  std::size_t best_k = 0;
  std::vector<std::size_t> probes;  // where recent passes found their largest deviation
  coarse_to_fine(cand.size(), best_k, [&](std::size_t k) {
    const std::size_t i = cand[k], p0 = t.at[i];
    ++best.candidates;
    const double m = t.T[p0], lx = t.lv[p0];
    const double sum_rel = t.sum_log[p0] - m * lx;
    if (!(sum_rel > 0) || m < 2) return;
    const double tau = 1 + m / sum_rel;  // Clauset et al. (2009) Eq. (3.1)
    const double a = 1 - tau, inv = 1 / m;
    // Upper-end guard m ln(1 - e) < ln p, e = (x_max/xmin)^(1-tau). Since ln(1 - e) >= -e - e^2
    // (e <= 1/2), a screened e with a margin clears most candidates without exp and log1p.
    const double e_up = detail::exp_nonpositive(a * (lmax - lx)) * (1 + 1e-13);
    if (!(e_up <= 0.5 && m * e_up * (1 + e_up) < -log_guard * (1 - 1e-12)) &&
        m * std::log1p(-std::exp(a * (lmax - lx))) < log_guard) {
      ++best.guarded;
      return;
    }
    // A deviation anywhere bounds the supremum from below: screened, with a margin.
    if (best.found)
      for (std::size_t q : probes) {
        if (q < p0) continue;
        const double F = 1 - detail::exp_nonpositive(a * (t.lv[q] - lx));
        const double e =
            std::max(std::abs((m - t.T[q]) * inv - F), std::abs((m - t.T[q + 1]) * inv - F));
        if (e > best.ks + kScreen) return;
      }
    std::size_t arg = p0;
    const double stop = best.found ? best.ks : INFINITY;
    const double d = pure_ks(t, p0, a, stop, arg);
    if (probes.size() < 4)
      probes.push_back(arg);
    else
      probes[best.candidates % 4] = arg;
    if (d <= stop && better(best, d, s.value[i])) {
      best.found = true;
      best.ks = d;
      best.xmin = s.value[i];
      best_k = k;
    }
  });
  return finish(best, s, o);
}

// Every other model and data kind: the fits from suffix sums of the tail (O(1) in the
// sample size), the cutoff fits warm-started from the previous candidate's optimum, and
// the KS distance stopped once it exceeds the best so far.
ScanResult scan_pruned(const Sample& s, Model m, const std::vector<std::size_t>& cand,
                       const ScanOptions& o, double xmax, std::size_t hi) {
  ScanResult best;
  const double u = s.lattice_unit;
  const bool disc = u > 0;
  std::vector<detail::RangeSums> suf(hi + 1);
  for (std::size_t i = hi; i-- > 0;) {
    detail::RangeSums r = suf[i + 1];
    const double w = s.count[i];
    if (w > 0) {
      r.n += w;
      r.sum_log += w * s.log_value[i];
      r.sum_log2 += w * s.log_value[i] * s.log_value[i];
      r.sum_x += w * s.value[i];
      ++r.distinct;
    }
    suf[i] = r;
  }
  const double log_guard = std::log(o.upper_guard_p);
  std::vector<std::size_t> probes;  // argmax positions of recent KS passes (continuous)
  detail::CutoffStart warm;
  std::size_t best_k = 0;
  coarse_to_fine(cand.size(), best_k, [&](std::size_t k) {
    const std::size_t i = cand[k];
    const double x = s.value[i];
    ++best.candidates;
    ModelFit f;
    if (m == Model::cutoff)
      f = disc ? detail::fit_cutoff_discrete_sums(suf[i], u, x, &warm)
               : detail::fit_cutoff_sums(suf[i], x, &warm);
    else if (disc)
      f = detail::fit_discrete_sums(suf[i], u, m, x, xmax);
    else
      f = m == Model::truncated ? detail::fit_truncated_sums(suf[i], x, xmax)
                                : fit_powerlaw(s, x, false);
    if (!f.usable()) return;
    if (m == Model::cutoff) warm = {f.tau, std::log(f.lambda * x)};
    if (m == Model::powerlaw && upper_end_log_p(f, s.value.back()) < log_guard) {
      ++best.guarded;
      return;
    }
    const double stop = best.found ? best.ks : INFINITY;
    double d = NAN;
    if (disc) {
      d = detail::ks_distance_below(s, f, stop);
    } else {
      // Continuous: first the deviation at the points where recent candidates had their
      // largest one (a lower bound of this candidate's supremum), then the full pass.
      const detail::ContinuousCdf F(f);
      const double m = suf[i].n;
      auto dev = [&](std::size_t j) {
        const double Fj = F(s.value[j]);
        return std::max(std::abs((m - suf[j].n) / m - Fj), std::abs((m - suf[j + 1].n) / m - Fj));
      };
      for (std::size_t j : probes)
        if (j >= i && j < hi && dev(j) > stop) return;  // NaN compares false: the pass decides
      d = 0;
      std::size_t arg = i;
      for (std::size_t j = i; j < hi && d <= stop; ++j) {
        if (s.count[j] == 0) continue;
        const double e = dev(j);
        if (!std::isfinite(e)) {
          d = NAN;
          break;
        }
        if (e > d) {
          d = e;
          arg = j;
        }
      }
      if (probes.size() < 4)
        probes.push_back(arg);
      else
        probes[best.candidates % 4] = arg;
    }
    if (!std::isfinite(d) || d > stop) return;
    if (better(best, d, x)) {
      best.found = true;
      best.ks = d;
      best.xmin = x;
      best_k = k;
    }
  });
  return finish(best, s, o);
}

// The reference: every candidate in ascending order, fitted from scratch with its full
// KS distance.
ScanResult scan_plain(const Sample& s, Model m, const std::vector<std::size_t>& cand,
                      const ScanOptions& o, double xmax) {
  ScanResult best;
  for (std::size_t i : cand) {
    ModelFit f = fit_model(s, m, s.value[i], xmax);
    ++best.candidates;
    if (!f.usable() || !std::isfinite(f.ks)) continue;
    if (m == Model::powerlaw && upper_end_log_p(f, s.value.back()) < std::log(o.upper_guard_p)) {
      ++best.guarded;
      continue;
    }
    if (better(best, f.ks, s.value[i])) {
      best.found = true;
      best.ks = f.ks;
      best.xmin = s.value[i];
    }
  }
  return finish(best, s, o);
}

}  // namespace

ScanResult scan_xmin(const Sample& s, Model m, const ScanOptions& o) {
  const bool disc = s.lattice_unit > 0;
  const double xmax =
      m == Model::truncated ? (std::isinf(o.xmax) ? s.value.back() : o.xmax) : INFINITY;
  const std::size_t hi = upper_index(s, xmax);
  const auto c = candidates(s, hi, o);
  if (!o.prune) return scan_plain(s, m, c, o, xmax);
  if (m == Model::powerlaw && !disc) return scan_pure_fast(s, c, o);
  return scan_pruned(s, m, c, o, xmax, hi);
}

}  // namespace fragkit::fit
