// Continuous maximum-likelihood estimators (see estimators.hpp for the sources).
#include <fmt/format.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_gamma.h>

#include <algorithm>
#include <cmath>

#include "fit_core.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fit/estimators.hpp"
#include "numeric.hpp"

namespace fragkit::fit {

namespace detail {
RangeSums range_sums(const Sample& s, std::size_t lo, std::size_t hi) {
  RangeSums r;
  for (std::size_t i = lo; i < hi; ++i) {
    double w = s.count[i];
    if (w == 0) continue;
    r.n += w;
    r.sum_log += w * s.log_value[i];
    r.sum_log2 += w * s.log_value[i] * s.log_value[i];
    r.sum_x += w * s.value[i];
    ++r.distinct;
  }
  return r;
}
}  // namespace detail

using detail::range_sums;
using detail::RangeSums;
using detail::Stopwatch;

const char* to_string(Model m) {
  switch (m) {
    case Model::powerlaw:
      return "powerlaw";
    case Model::truncated:
      return "truncated";
    case Model::cutoff:
      return "cutoff";
  }
  return "?";
}

Model parse_model(const std::string& name, const char* owner) {
  if (name == "powerlaw") return Model::powerlaw;
  if (name == "truncated") return Model::truncated;
  if (name == "cutoff") return Model::cutoff;
  throw Error::parameter(owner, "model", name, "one of powerlaw, truncated, cutoff");
}

const char* to_string(FitStatus s) {
  switch (s) {
    case FitStatus::ok:
      return "ok";
    case FitStatus::not_applicable:
      return "not_applicable";
    case FitStatus::unusable:
      return "unusable";
    case FitStatus::failed:
      return "failed";
  }
  return "?";
}

void disable_gsl_abort() { gsl_set_error_handler_off(); }

double ModelFit::log_density(double x) const {
  return -tau * std::log(x / xmin) - lambda * x - log_norm;
}

namespace {

ModelFit start(Model m, double xmin, double xmax) {
  ModelFit f;
  f.model = m;
  f.xmin = xmin;
  f.xmax = xmax;
  return f;
}

ModelFit unusable(ModelFit f, std::string why) {
  f.status = FitStatus::unusable;
  f.message = std::move(why);
  return f;
}

// ln of J(tau, mu) = ∫_1^∞ y^-tau e^(-mu y) dy = mu^(tau-1) Γ(1-tau, mu); NaN on GSL error.
double log_j(double tau, double mu) {
  double g = detail::gamma_upper(1 - tau, mu);
  if (!(g > 0)) return NAN;
  return (tau - 1) * std::log(mu) + std::log(g);
}

}  // namespace

ModelFit fit_powerlaw(const Sample& s, double xmin, bool compute_ks) {
  Stopwatch clock;
  ModelFit f = start(Model::powerlaw, xmin, INFINITY);
  if (!(xmin > 0) || !std::isfinite(xmin))
    throw Error::parameter("fit_powerlaw", "xmin", xmin, "xmin > 0 and finite");
  std::size_t lo = lower_index(s, xmin);
  RangeSums r = range_sums(s, lo, s.distinct());
  f.n_tail = r.n;
  double sum_rel = r.sum_log - r.n * std::log(xmin);
  if (r.n < 2) return unusable(f, fmt::format("only {} point(s) >= xmin = {:.6g}", r.n, xmin));
  if (!(sum_rel > 0)) return unusable(f, "all points in the tail equal xmin: no spread to fit");
  f.tau = 1 + r.n / sum_rel;  // Clauset et al. (2009) Eq. (3.1)
  f.tau_err = (f.tau - 1) / std::sqrt(r.n);
  f.log_norm = std::log(xmin / (f.tau - 1));
  f.log_likelihood = -f.tau * sum_rel - r.n * f.log_norm;
  f.status = FitStatus::ok;
  if (compute_ks) f.ks = ks_distance(s, f);
  f.seconds = clock.seconds();
  return f;
}

ModelFit detail::fit_truncated_sums(const RangeSums& r, double xmin, double xmax) {
  ModelFit f = start(Model::truncated, xmin, xmax);
  f.n_tail = r.n;
  if (r.n < 2 || r.distinct < 2)
    return unusable(f, fmt::format("fewer than 2 distinct values in [{:.6g}, {:.6g}]", xmin, xmax));
  double L = std::log(xmax / xmin);
  double mean_u = r.sum_log / r.n - std::log(xmin);
  // Mean-log equation of the bounded power law (Aban et al. 2006); monotone in s = 1 - tau.
  auto g = [&](double y) { return detail::mean_u_bounded(y / L, L) - mean_u; };
  double ylo = -2, yhi = 2;
  while (g(ylo) > 0 && ylo > -1e5) ylo *= 2;
  while (g(yhi) < 0 && yhi < 1e5) yhi *= 2;
  double y = 0;
  if (g(ylo) > 0 || g(yhi) < 0) {
    f.at_bound = true;
    y = g(ylo) > 0 ? ylo : yhi;
    f.message = fmt::format("tau at the search bound {:.6g}: data pile up at one end of the range",
                            1 - y / L);
  } else if (!detail::brent_root(g, ylo, yhi, y)) {
    f.status = FitStatus::failed;
    f.message = "Brent root of the mean-log equation did not converge";
    return f;
  }
  double sl = y / L;
  f.tau = 1 - sl;
  f.tau_err = 1 / std::sqrt(r.n * detail::var_u_bounded(sl, L));
  f.log_norm = std::log(xmin) + detail::log_int_exp(sl, L);
  f.log_likelihood = -f.tau * (r.sum_log - r.n * std::log(xmin)) - r.n * f.log_norm;
  f.status = FitStatus::ok;
  return f;
}

ModelFit fit_truncated(const Sample& s, double xmin, double xmax, bool compute_ks) {
  Stopwatch clock;
  if (!(xmin > 0) || !std::isfinite(xmin))
    throw Error::parameter("fit_truncated", "xmin", xmin, "xmin > 0 and finite");
  if (!(xmax > xmin) || !std::isfinite(xmax))
    throw Error::parameter("fit_truncated", "xmax", xmax,
                           fmt::format("xmax > xmin = {:.6g} and finite", xmin));
  ModelFit f = detail::fit_truncated_sums(range_sums(s, lower_index(s, xmin), upper_index(s, xmax)),
                                          xmin, xmax);
  if (f.usable() && compute_ks) f.ks = ks_distance(s, f);
  f.seconds = clock.seconds();
  return f;
}

ModelFit fit_cutoff(const Sample& s, double xmin, bool compute_ks) {
  Stopwatch clock;
  if (!(xmin > 0) || !std::isfinite(xmin))
    throw Error::parameter("fit_cutoff", "xmin", xmin, "xmin > 0 and finite");
  ModelFit f = detail::fit_cutoff_sums(range_sums(s, lower_index(s, xmin), s.distinct()), xmin);
  if (f.usable() && compute_ks) f.ks = ks_distance(s, f);
  f.seconds = clock.seconds();
  return f;
}

ModelFit detail::fit_cutoff_sums(const RangeSums& r, double xmin, const CutoffStart* warm) {
  ModelFit f = start(Model::cutoff, xmin, INFINITY);
  f.n_tail = r.n;
  if (r.n < 3 || r.distinct < 3)
    return unusable(f, fmt::format("fewer than 3 distinct values >= xmin = {:.6g}", xmin));
  double su = r.sum_log - r.n * std::log(xmin);  // Σ ln(x/xmin)
  double sy = r.sum_x / xmin;                    // Σ x/xmin
  constexpr double kTauLo = -5, kTauHi = 10, kMuLo = 1e-12, kMuHi = 500;
  // Negative log-likelihood per point, mu = lambda xmin; Z = xmin J(tau, mu). Convex in tau
  // at fixed mu (exponential family), so profile: inner Brent in tau, outer in ln mu.
  auto nll = [&](double tau, double mu) {
    double lj = log_j(tau, mu);
    return std::isfinite(lj) ? (tau * su + mu * sy) / r.n + lj : 1e300;
  };
  bool tau_edge = false;
  const bool warm_ok = warm && std::isfinite(warm->tau) && std::isfinite(warm->lmu);
  double last_tau = warm_ok ? std::clamp(warm->tau, kTauLo, kTauHi) : NAN;
  auto profile_tau = [&](double mu, bool& edge) -> double {
    double t = NAN;
    auto g = [&](double x) { return nll(x, mu); };
    if (warm_ok && detail::minimize_from(g, kTauLo, kTauHi, last_tau, 0.02, t, edge)) {
      last_tau = t;
      return t;
    }
    if (!detail::minimize_grid(g, kTauLo, kTauHi, 30, t, edge)) return NAN;
    return t;
  };
  auto profile = [&](double lmu) {
    bool e = false;
    double t = profile_tau(std::exp(lmu), e);
    return std::isfinite(t) ? nll(t, std::exp(lmu)) : 1e300;
  };
  double lmu = NAN;
  bool mu_edge = false;
  const double lmu_lo = std::log(kMuLo), lmu_hi = std::log(kMuHi);
  if (!(warm_ok &&
        detail::minimize_from(profile, lmu_lo, lmu_hi, std::clamp(warm->lmu, lmu_lo, lmu_hi), 0.1,
                              lmu, mu_edge)) &&
      !detail::minimize_grid(profile, lmu_lo, lmu_hi, 40, lmu, mu_edge)) {
    f.status = FitStatus::failed;
    f.message =
        "the cutoff likelihood is not finite anywhere in tau in [-5, 10], lambda xmin in [1e-12, "
        "500]";
    return f;
  }
  double tau = profile_tau(std::exp(lmu), tau_edge);
  double best = nll(tau, std::exp(lmu));
  if (!std::isfinite(tau) || best >= 1e299) {
    f.status = FitStatus::failed;
    f.message = "the profile likelihood of the cutoff model has no finite minimum";
    return f;
  }
  double mu = std::exp(lmu);
  std::string bound;
  if (mu_edge && lmu < 0)
    bound = "lambda at its lower bound 1e-12/xmin (no cutoff detectable)";
  else if (mu_edge)
    bound = "lambda at its upper bound 500/xmin (cutoff at xmin)";
  if (tau_edge) bound = fmt::format("tau at its bound {:.4g}", tau);
  if (!bound.empty()) {
    f.at_bound = true;
    f.message = bound;
  }
  f.tau = tau;
  f.lambda = mu / xmin;
  f.log_norm = std::log(xmin) + log_j(tau, mu);
  f.log_likelihood = -r.n * (best + std::log(xmin));
  // Fisher information n Cov(ln y, y) = n Hessian of ln J (exponential family).
  double ht = 1e-4, hm = 1e-4 * mu;
  auto lj = [&](double t, double m) { return log_j(t, m); };
  double c = lj(tau, mu);
  double a11 = (lj(tau + ht, mu) - 2 * c + lj(tau - ht, mu)) / (ht * ht);
  double a22 = (lj(tau, mu + hm) - 2 * c + lj(tau, mu - hm)) / (hm * hm);
  double a12 = (lj(tau + ht, mu + hm) - lj(tau + ht, mu - hm) - lj(tau - ht, mu + hm) +
                lj(tau - ht, mu - hm)) /
               (4 * ht * hm);
  double det = a11 * a22 - a12 * a12;
  if (det > 0 && std::isfinite(det)) {
    f.tau_err = std::sqrt(a22 / (det * r.n));
    f.lambda_err = std::sqrt(a11 / (det * r.n)) / xmin;
  } else if (a11 > 0 && std::isfinite(a11)) {
    f.tau_err = 1 / std::sqrt(a11 * r.n);  // lambda on its bound: the error of tau at fixed lambda
  }
  f.status = FitStatus::ok;
  return f;
}

detail::ContinuousCdf::ContinuousCdf(const ModelFit& fit) : f(fit) {
  if (f.model == Model::truncated) L = std::log(f.xmax / f.xmin);
  if (f.model == Model::cutoff) g0 = detail::gamma_upper(1 - f.tau, f.lambda * f.xmin);
}

double detail::ContinuousCdf::operator()(double x) const {
  const double u = std::log(x / f.xmin);
  switch (f.model) {
    case Model::powerlaw:
      return -std::expm1((1 - f.tau) * u);
    case Model::truncated:
      return detail::cdf_u_bounded(1 - f.tau, u, L);
    case Model::cutoff: {
      if (!(g0 > 0)) return NAN;
      const double g = detail::gamma_upper(1 - f.tau, f.lambda * x);
      return std::isfinite(g) ? 1 - g / g0 : 1.0;
    }
  }
  return NAN;
}

double ks_distance_discrete(const Sample& s, const ModelFit& f, double stop_above);  // discrete.cpp

double ks_distance(const Sample& s, const ModelFit& f) {
  return detail::ks_distance_below(s, f, INFINITY);
}

double detail::ks_distance_below(const Sample& s, const ModelFit& f, double stop_above) {
  if (!f.usable()) return NAN;
  if (f.discrete) return ks_distance_discrete(s, f, stop_above);
  std::size_t lo = lower_index(s, f.xmin), hi = upper_index(s, f.xmax);
  double n = 0;
  for (std::size_t i = lo; i < hi; ++i) n += s.count[i];
  if (n <= 0) return NAN;
  const detail::ContinuousCdf model(f);
  double c = 0, d = 0;
  for (std::size_t i = lo; i < hi; ++i) {
    if (s.count[i] == 0) continue;
    double F = model(s.value[i]);
    if (!std::isfinite(F)) return NAN;
    d = std::max(d, std::abs(c / n - F));
    c += s.count[i];
    d = std::max(d, std::abs(c / n - F));
    if (d > stop_above) return d;  // cannot be the minimum the caller looks for
  }
  return d;
}

double log_likelihood(const Sample& s, const ModelFit& f) {
  std::size_t lo = lower_index(s, f.xmin), hi = upper_index(s, f.xmax);
  double l = 0;
  for (std::size_t i = lo; i < hi; ++i)
    if (s.count[i] > 0) l += s.count[i] * f.log_density(s.value[i]);
  return l;
}

ModelFit fit_model(const Sample& s, Model m, double xmin, double xmax, bool compute_ks) {
  bool disc = s.lattice_unit > 0;
  switch (m) {
    case Model::powerlaw:
      return disc ? fit_powerlaw_discrete(s, xmin, compute_ks) : fit_powerlaw(s, xmin, compute_ks);
    case Model::truncated:
      return disc ? fit_truncated_discrete(s, xmin, xmax, compute_ks)
                  : fit_truncated(s, xmin, xmax, compute_ks);
    case Model::cutoff:
      return disc ? fit_cutoff_discrete(s, xmin, compute_ks) : fit_cutoff(s, xmin, compute_ks);
  }
  return {};
}

}  // namespace fragkit::fit
