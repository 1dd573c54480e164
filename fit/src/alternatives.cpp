#include "fragkit/fit/alternatives.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sf_erf.h>

#include <cmath>

#include "numeric.hpp"

namespace fragkit::fit {

namespace {
struct Sums {
  double n = 0, sl = 0, sl2 = 0, sx = 0;
};
Sums sums(const Sample& s, double a, double b) {
  Sums r;
  for (std::size_t i = lower_index(s, a); i < upper_index(s, b); ++i) {
    double w = s.count[i], l = s.log_value[i];
    r.n += w;
    r.sl += w * l;
    r.sl2 += w * l * l;
    r.sx += w * s.value[i];
  }
  return r;
}
// ln(Phi(zb) - Phi(za)), accurate in both tails.
double log_gauss_mass(double za, double zb) {
  double p = za > 0 ? gsl_cdf_ugaussian_Q(za) - gsl_cdf_ugaussian_Q(zb)
                    : gsl_cdf_ugaussian_P(zb) - gsl_cdf_ugaussian_P(za);
  return p > 0 ? std::log(p) : -INFINITY;
}
}  // namespace

double LognormalFit::log_density(double x) const {
  double l = std::log(x);
  return -l - (l - mu) * (l - mu) / (2 * sigma * sigma) - log_norm;
}
double ExponentialFit::log_density(double x) const { return -rate * x - log_norm; }

LognormalFit fit_lognormal(const Sample& s, double a, double b) {
  LognormalFit f;
  f.xmin = a;
  f.xmax = b;
  Sums r = sums(s, a, b);
  if (r.n < 3) return f;
  double la = std::log(a), lb = std::isinf(b) ? INFINITY : std::log(b);
  auto norm = [&](double mu, double sg) {
    return std::log(sg) + 0.5 * std::log(2 * M_PI) +
           log_gauss_mass((la - mu) / sg, std::isinf(lb) ? INFINITY : (lb - mu) / sg);
  };
  auto nll = [&](double mu, double lsg) {
    double sg = std::exp(lsg);
    if (lsg < std::log(1e-4) || lsg > std::log(1e3) || std::abs(mu - la) > 1e4) return 1e300;
    double ln = norm(mu, sg);
    if (!std::isfinite(ln)) return 1e300;
    return (r.sl + (r.sl2 - 2 * mu * r.sl + r.n * mu * mu) / (2 * sg * sg)) / r.n + ln;
  };
  double mean = r.sl / r.n, var = std::max(r.sl2 / r.n - mean * mean, 1e-8);
  double mu = mean, lsg = 0.5 * std::log(var);
  int it = 0;
  detail::nelder_mead_2d(nll, mu, lsg, 0.5, 0.3, it);
  if (nll(mu, lsg) >= 1e299) return f;
  f.mu = mu;
  f.sigma = std::exp(lsg);
  f.log_norm = norm(mu, f.sigma);
  f.ok = true;
  return f;
}

ExponentialFit fit_exponential(const Sample& s, double a, double b) {
  ExponentialFit f;
  f.xmin = a;
  f.xmax = b;
  Sums r = sums(s, a, b);
  if (r.n < 2) return f;
  double mean_excess = r.sx / r.n - a;
  if (!(mean_excess > 0)) return f;
  // ln p(x) = ln rate - rate (x - a) - ln(1 - e^{-rate (b - a)})
  auto log_norm = [&](double rate) {
    double c = -std::log(rate) - rate * a;
    if (std::isfinite(b)) c += std::log(-std::expm1(-rate * (b - a)));
    return c;
  };
  double rate = 1 / mean_excess;
  if (std::isfinite(b)) {
    auto nll = [&](double lr) {
      double q = std::exp(lr);
      return q * r.sx / r.n + log_norm(q);
    };
    double lo = std::log(rate) - 20, hi = std::log(rate) + 20, bestl = std::log(rate),
           best = nll(bestl);
    for (int i = 0; i <= 80; ++i) {
      double l = lo + (hi - lo) * i / 80, v = nll(l);
      if (v < best) {
        best = v;
        bestl = l;
      }
    }
    double h = (hi - lo) / 80, l = bestl;
    if (detail::brent_min(nll, bestl - h, bestl, bestl + h, l)) bestl = l;
    rate = std::exp(bestl);
  }
  f.rate = rate;
  f.log_norm = log_norm(rate);
  f.ok = std::isfinite(f.log_norm);
  return f;
}

VuongTest vuong_test(const Sample& s, double a, double b, const std::function<double(double)>& p1,
                     const std::function<double(double)>& p2, std::string against) {
  VuongTest t;
  t.against = std::move(against);
  double n = 0, sr = 0, sr2 = 0;
  for (std::size_t i = lower_index(s, a); i < upper_index(s, b); ++i) {
    if (s.count[i] == 0) continue;
    double r = p1(s.value[i]) - p2(s.value[i]);
    n += s.count[i];
    sr += s.count[i] * r;
    sr2 += s.count[i] * r * r;
  }
  if (n < 2 || !std::isfinite(sr)) return t;
  double var = sr2 / n - (sr / n) * (sr / n);
  t.R = sr;
  t.n = n;
  t.ok = true;
  t.p = var > 0 ? gsl_sf_erfc(std::abs(sr) / std::sqrt(2 * n * var)) : (sr == 0 ? 1 : 0);
  return t;
}

NestedTest nested_cutoff_test(const ModelFit& pure, const ModelFit& cutoff) {
  NestedTest t;
  if (!pure.usable() || !cutoff.usable() || pure.xmin != cutoff.xmin) return t;
  t.lr = std::max(0.0, 2 * (cutoff.log_likelihood - pure.log_likelihood));
  t.p = t.lr > 0 ? 0.5 * gsl_cdf_chisq_Q(t.lr, 1) : 1.0;  // Self & Liang (1987) boundary mixture
  t.ok = true;
  return t;
}

}  // namespace fragkit::fit
