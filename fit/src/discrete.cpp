// Discrete maximum-likelihood estimators for k = x / lattice_unit: Hurwitz-zeta
// normalisation (Clauset et al. 2009, Eq. (3.5)); bounded and cutoff variants by direct
// summation with a midpoint-integral tail.
#include <fmt/format.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_gamma.h>
#include <gsl/gsl_sf_zeta.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fit_core.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fit/estimators.hpp"
#include "numeric.hpp"

namespace fragkit::fit {

using detail::Stopwatch;

namespace {

constexpr std::size_t kDirectTerms = 1000;  // terms summed exactly before the Euler-Maclaurin tail

// ∫_A^B x^-tau e^(-lam x) dx (B may be inf); NaN on GSL error.
double tail_integral(double tau, double lam, double A, double B) {
  if (lam == 0) {
    if (std::isinf(B)) return tau > 1 ? std::pow(A, 1 - tau) / (tau - 1) : NAN;
    if (std::abs(tau - 1) < 1e-12) return std::log(B / A);
    return (std::pow(B, 1 - tau) - std::pow(A, 1 - tau)) / (1 - tau);
  }
  double ga = detail::gamma_upper(1 - tau, lam * A);
  double gb = std::isfinite(B) ? detail::gamma_upper(1 - tau, lam * B) : 0;
  if (!std::isfinite(ga)) return NAN;
  if (!std::isfinite(gb)) gb = 0;
  return std::pow(lam, tau - 1) * (ga - gb);
}

// ln Z, Z = Σ_{k=kmin}^{kmax} k^-tau e^(-lam k) (kmax may be inf). NaN when not defined.
double log_z(double tau, double lam, double kmin, double kmax) {
  if (lam == 0 && std::isinf(kmax)) {
    gsl_sf_result z;
    if (tau <= 1 || gsl_sf_hzeta_e(tau, kmin, &z) != GSL_SUCCESS || !(z.val > 0)) return NAN;
    return std::log(z.val);
  }
  // Scale by the first term to avoid overflow: Σ exp(t_k - t_kmin).
  double t0 = -tau * std::log(kmin) - lam * kmin;
  double last = std::min(kmax, kmin + static_cast<double>(kDirectTerms) - 1);
  double sum = 0;
  double k = kmin;
  // With lam > 0 the terms decay at least like e^(-lam k / 2) once lam k > 2 tau: stop when
  // the geometric bound on the rest is below 1e-17 of the sum.
  double geo = lam > 0 ? -std::expm1(-lam / 2) : 0;
  for (; k <= last; k += 1) {
    double term = std::exp(-tau * std::log(k) - lam * k - t0);
    sum += term;
    if (lam > 0 && lam * k > 2 * tau && term < 1e-17 * sum * geo) return std::log(sum) + t0;
  }
  if (last < kmax) {
    // Euler-Maclaurin: Σ_{k=K}^{M} f(k) = ∫_K^M f + (f(K) + f(M))/2 + (f'(M) - f'(K))/12 + O(f''' /
    // 720), f(x) = x^-tau e^(-lam x), f' = -f (tau/x + lam); K = last + 1, M = kmax (f(M) = 0 at
    // inf).
    double K = last + 1;
    auto fx = [&](double x) { return std::exp(-tau * std::log(x) - lam * x); };
    double rest = tail_integral(tau, lam, K, kmax);
    if (!std::isfinite(rest)) return NAN;
    rest += fx(K) / 2 + fx(K) * (tau / K + lam) / 12;
    if (std::isfinite(kmax)) rest += fx(kmax) / 2 - fx(kmax) * (tau / kmax + lam) / 12;
    sum += rest * std::exp(-t0);
  }
  if (!(sum > 0) || !std::isfinite(sum)) return NAN;
  return std::log(sum) + t0;
}

struct Tail {
  double n = 0, sum_logk = 0, sum_k = 0;
  double kmin = 0, kmax = INFINITY;
  std::size_t distinct = 0;
};

Tail tail(const detail::RangeSums& r, double u, double xmin, double xmax) {
  Tail t;
  t.kmin = std::max(1.0, std::ceil(xmin / u - 1e-9));
  t.kmax = std::isinf(xmax) ? INFINITY : std::floor(xmax / u + 1e-9);
  t.n = r.n;
  t.sum_logk = r.sum_log - r.n * std::log(u);  // Σ ln k, k = x / u
  t.sum_k = r.sum_x / u;
  t.distinct = r.distinct;
  return t;
}

ModelFit begin(Model m, double xmin, double xmax) {
  ModelFit f;
  f.model = m;
  f.discrete = true;
  f.xmin = xmin;
  f.xmax = xmax;
  return f;
}

void require_lattice(const Sample& s, const char* who) {
  if (!(s.lattice_unit > 0))
    throw Error::parameter(who, "lattice_unit", s.lattice_unit,
                           "> 0 (integer data) for a discrete fit");
}

// 1D fit of tau for lam = 0 on [kmin, kmax]: coarse scan then Brent.
ModelFit fit_1d(const Tail& t, double u, Model m, double xmin, double xmax, double tau_lo) {
  ModelFit f = begin(m, xmin, xmax);
  f.n_tail = t.n;
  if (t.distinct < 2) {
    f.status = FitStatus::unusable;
    f.message = fmt::format("fewer than 2 distinct values in [{:.6g}, {:.6g}]", xmin, xmax);
    return f;
  }
  double kmax = m == Model::truncated ? t.kmax : INFINITY;
  auto nll = [&](double tau) {
    double lz = log_z(tau, 0, t.kmin, kmax);
    return std::isfinite(lz) ? tau * t.sum_logk / t.n + lz : 1e300;
  };
  constexpr double kTauHi = 10;
  double tau = NAN;
  bool edge = false;
  if (!detail::minimize_grid(nll, tau_lo, kTauHi, 60, tau, edge) || nll(tau) >= 1e299) {
    f.status = FitStatus::failed;
    f.message = "the discrete likelihood is not finite anywhere in the tau range";
    return f;
  }
  if (edge) {
    f.at_bound = true;
    f.message = fmt::format("tau at its search bound {:.4g}", tau);
  }
  double lz = log_z(tau, 0, t.kmin, kmax);
  double dh = 1e-4;
  double var =
      (log_z(tau + dh, 0, t.kmin, kmax) - 2 * lz + log_z(tau - dh, 0, t.kmin, kmax)) / (dh * dh);
  f.tau = tau;
  f.tau_err = var > 0 ? 1 / std::sqrt(t.n * var) : NAN;  // σ = 1/sqrt(n Var_tau(ln k))
  // ln p(k) = -tau ln k - ln Z = -tau ln(x/xmin) - [ln Z + tau ln(xmin/u)]
  f.log_norm = lz + tau * std::log(xmin / u);
  f.log_likelihood = -tau * t.sum_logk - t.n * lz;
  f.status = FitStatus::ok;
  return f;
}

}  // namespace

ModelFit detail::fit_discrete_sums(const RangeSums& r, double u, Model m, double xmin,
                                   double xmax) {
  if (m == Model::truncated) return fit_1d(tail(r, u, xmin, xmax), u, m, xmin, xmax, -5.0);
  return fit_1d(tail(r, u, xmin, INFINITY), u, Model::powerlaw, xmin, INFINITY, 1.0 + 1e-6);
}

namespace {
ModelFit with_ks(const Sample& s, ModelFit f, bool compute_ks, const Stopwatch& clock) {
  if (f.usable() && compute_ks) f.ks = ks_distance(s, f);
  f.seconds = clock.seconds();
  return f;
}
}  // namespace

ModelFit fit_powerlaw_discrete(const Sample& s, double xmin, bool compute_ks) {
  require_lattice(s, "fit_powerlaw_discrete");
  Stopwatch clock;
  auto r = detail::range_sums(s, lower_index(s, xmin), s.distinct());
  return with_ks(s, detail::fit_discrete_sums(r, s.lattice_unit, Model::powerlaw, xmin, INFINITY),
                 compute_ks, clock);
}

ModelFit fit_truncated_discrete(const Sample& s, double xmin, double xmax, bool compute_ks) {
  require_lattice(s, "fit_truncated_discrete");
  if (!(xmax > xmin) || !std::isfinite(xmax))
    throw Error::parameter("fit_truncated_discrete", "xmax", xmax, "xmax > xmin and finite");
  Stopwatch clock;
  auto r = detail::range_sums(s, lower_index(s, xmin), upper_index(s, xmax));
  return with_ks(s, detail::fit_discrete_sums(r, s.lattice_unit, Model::truncated, xmin, xmax),
                 compute_ks, clock);
}

ModelFit fit_cutoff_discrete(const Sample& s, double xmin, bool compute_ks) {
  require_lattice(s, "fit_cutoff_discrete");
  Stopwatch clock;
  auto r = detail::range_sums(s, lower_index(s, xmin), s.distinct());
  return with_ks(s, detail::fit_cutoff_discrete_sums(r, s.lattice_unit, xmin), compute_ks, clock);
}

ModelFit detail::fit_cutoff_discrete_sums(const RangeSums& r, double u, double xmin,
                                          const CutoffStart* warm) {
  ModelFit f = begin(Model::cutoff, xmin, INFINITY);
  Tail t = tail(r, u, xmin, INFINITY);
  f.n_tail = t.n;
  if (t.distinct < 3) {
    f.status = FitStatus::unusable;
    f.message = fmt::format("fewer than 3 distinct values >= xmin = {:.6g}", xmin);
    return f;
  }
  constexpr double kTauLo = -5, kTauHi = 10;
  const double mu_lo = 1e-12, mu_hi = 500;  // bounds on lam * kmin
  auto nll = [&](double tau, double lam) {
    double lz = log_z(tau, lam, t.kmin, INFINITY);
    return std::isfinite(lz) ? (tau * t.sum_logk + lam * t.sum_k) / t.n + lz : 1e300;
  };
  const bool warm_ok = warm && std::isfinite(warm->tau) && std::isfinite(warm->lmu);
  double last_tau = warm_ok ? std::clamp(warm->tau, kTauLo, kTauHi) : NAN;
  auto profile_tau = [&](double lam, bool& edge) -> double {
    double x = NAN;
    auto g = [&](double a) { return nll(a, lam); };
    if (warm_ok && detail::minimize_from(g, kTauLo, kTauHi, last_tau, 0.02, x, edge)) {
      last_tau = x;
      return x;
    }
    if (!detail::minimize_grid(g, kTauLo, kTauHi, 16, x, edge)) return NAN;
    return x;
  };
  auto profile = [&](double lmu) {
    bool e = false;
    double lam = std::exp(lmu) / t.kmin;
    double x = profile_tau(lam, e);
    return std::isfinite(x) ? nll(x, lam) : 1e300;
  };
  double lmu = NAN;
  bool mu_edge = false, tau_edge = false;
  const double lmu_lo = std::log(mu_lo), lmu_hi = std::log(mu_hi);
  if (!(warm_ok &&
        detail::minimize_from(profile, lmu_lo, lmu_hi, std::clamp(warm->lmu, lmu_lo, lmu_hi), 0.1,
                              lmu, mu_edge)) &&
      !detail::minimize_grid(profile, lmu_lo, lmu_hi, 24, lmu, mu_edge)) {
    f.status = FitStatus::failed;
    f.message = "the discrete cutoff likelihood is not finite anywhere in its parameter range";
    return f;
  }
  double lam = std::exp(lmu) / t.kmin;
  double tau = profile_tau(lam, tau_edge);
  if (!std::isfinite(tau) || nll(tau, lam) >= 1e299) {
    f.status = FitStatus::failed;
    f.message = "the profile likelihood of the discrete cutoff model has no finite minimum";
    return f;
  }
  if (mu_edge) {
    f.at_bound = true;
    f.message = lmu < 0 ? "lambda at its lower bound (no cutoff detectable)"
                        : "lambda at its upper bound (cutoff at xmin)";
  }
  if (tau_edge) {
    f.at_bound = true;
    f.message = fmt::format("tau at its bound {:.4g}", tau);
  }
  double lz = log_z(tau, lam, t.kmin, INFINITY);
  double ht = 1e-4, hl = 1e-4 * lam;
  auto L = [&](double a, double b) { return log_z(a, b, t.kmin, INFINITY); };
  double a11 = (L(tau + ht, lam) - 2 * lz + L(tau - ht, lam)) / (ht * ht);
  double a22 = (L(tau, lam + hl) - 2 * lz + L(tau, lam - hl)) / (hl * hl);
  double a12 = (L(tau + ht, lam + hl) - L(tau + ht, lam - hl) - L(tau - ht, lam + hl) +
                L(tau - ht, lam - hl)) /
               (4 * ht * hl);
  double det = a11 * a22 - a12 * a12;
  if (det > 0 && std::isfinite(det)) {
    f.tau_err = std::sqrt(a22 / (det * t.n));
    f.lambda_err = std::sqrt(a11 / (det * t.n)) / u;
  } else if (a11 > 0 && std::isfinite(a11)) {
    f.tau_err = 1 / std::sqrt(a11 * t.n);  // lambda on its bound: the error of tau at fixed lambda
  }
  f.tau = tau;
  f.lambda = lam / u;  // per unit of x
  f.log_norm = lz + tau * std::log(xmin / u);
  f.log_likelihood = -tau * t.sum_logk - lam * t.sum_k - t.n * lz;
  f.status = FitStatus::ok;
  return f;
}

// Discrete KS distance: sup over integers k of |E(k) - F(k)| with F from cumulative pmf.
double ks_distance_discrete(const Sample& s, const ModelFit& f, double stop_above) {
  double u = s.lattice_unit;
  std::size_t lo = lower_index(s, f.xmin), hi = upper_index(s, f.xmax);
  double n = 0;
  for (std::size_t i = lo; i < hi; ++i) n += s.count[i];
  if (n <= 0 || lo >= hi) return NAN;
  double kmin = std::max(1.0, std::ceil(f.xmin / u - 1e-9));
  double ktop = std::round(s.value[hi - 1] / u);
  double lam = f.lambda * u;
  double lz = f.log_norm - f.tau * std::log(f.xmin / u);  // ln Z
  double d = 0, c = 0, F = 0;
  std::size_t i = lo;
  if (ktop - kmin <= 2e6) {
    for (double k = kmin; k <= ktop && i < hi; k += 1) {
      F += std::exp(-f.tau * std::log(k) - lam * k - lz);
      if (std::round(s.value[i] / u) == k) {
        c += s.count[i];
        ++i;
      }
      d = std::max(d, std::abs(c / n - F));
      if (d > stop_above) return d;  // cannot be the minimum the caller looks for
    }
    return d;
  }
  if (f.model != Model::powerlaw) return NAN;
  gsl_sf_result z0;
  if (gsl_sf_hzeta_e(f.tau, kmin, &z0) != GSL_SUCCESS) return NAN;
  for (; i < hi; ++i) {
    double k = std::round(s.value[i] / u);
    gsl_sf_result zk, zk1;
    if (gsl_sf_hzeta_e(f.tau, k, &zk) != GSL_SUCCESS ||
        gsl_sf_hzeta_e(f.tau, k + 1, &zk1) != GSL_SUCCESS)
      return NAN;
    d = std::max(d, std::abs(c / n - (1 - zk.val / z0.val)));  // just below k
    c += s.count[i];
    d = std::max(d, std::abs(c / n - (1 - zk1.val / z0.val)));
    if (d > stop_above) return d;
  }
  return d;
}

}  // namespace fragkit::fit
