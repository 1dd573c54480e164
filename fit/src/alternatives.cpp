#include "fragkit/fit/alternatives.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sf_erf.h>

#include <algorithm>
#include <cmath>
#include <vector>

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
// ln Q(z), Q = 1 - Phi, accurate far into the tail (log erfc).
double log_q(double z) { return gsl_sf_log_erfc(z / M_SQRT2) - M_LN2; }
// ln(Phi(zb) - Phi(za)) for za < zb, accurate in both tails: from ln Q when both are on one side.
double log_gauss_mass(double za, double zb) {
  if (!(zb > za)) return -INFINITY;
  auto diff = [](double hi_tail,
                 double lo_tail) {  // ln(Q(hi_tail) - Q(lo_tail)), hi_tail < lo_tail
    double a = log_q(hi_tail), b = std::isinf(lo_tail) ? -INFINITY : log_q(lo_tail);
    return a + std::log1p(-std::exp(b - a));
  };
  if (za >= 0) return diff(za, zb);
  if (zb <= 0) return diff(-zb, -za);  // Phi(zb) - Phi(za) = Q(-zb) - Q(-za)
  double p = gsl_cdf_ugaussian_P(zb) - gsl_cdf_ugaussian_P(za);
  return p > 0 ? std::log(p) : -INFINITY;
}
}  // namespace

double LognormalFit::log_density(double x) const {
  if (unit > 0) {
    double k = std::round(x / unit);
    return log_gauss_mass((std::log((k - 0.5) * unit) - mu) / sigma,
                          (std::log((k + 0.5) * unit) - mu) / sigma) -
           log_norm;
  }
  double l = std::log(x);
  return -l - (l - mu) * (l - mu) / (2 * sigma * sigma) - log_norm;
}
double ExponentialFit::log_density(double x) const { return -rate * x - log_norm; }

namespace {
// ln(e^-A - e^-B) for 0 <= A < B (B may be inf).
double log_exp_diff(double A, double B) {
  if (!(B > A)) return -INFINITY;
  return -A + (std::isinf(B) ? 0.0 : std::log1p(-std::exp(A - B)));
}
}  // namespace

double StretchedExpFit::log_density(double x) const {
  if (unit > 0) {
    const double k = std::round(x / unit);
    return log_exp_diff(std::pow((k - 0.5) * unit / scale, beta),
                        std::pow((k + 0.5) * unit / scale, beta)) -
           log_norm;
  }
  const double y = x / scale;
  // Clauset et al. (2009), Table 2.1: f(x) = beta lambda x^(beta-1) e^(-lambda x^beta) on the range
  return std::log(beta / scale) + (beta - 1) * std::log(y) - std::pow(y, beta) - log_norm;
}

StretchedExpFit fit_stretched_exp(const Sample& s, double a, double b) {
  StretchedExpFit f;
  f.xmin = a;
  f.xmax = b;
  const double u = s.lattice_unit;
  f.unit = u;
  std::vector<double> lx, w, lo_edge, hi_edge;  // ln x (continuous) or the cell edges (lattice)
  double n = 0, slog = 0;
  for (std::size_t i = lower_index(s, a); i < upper_index(s, b); ++i) {
    if (s.count[i] == 0) continue;
    w.push_back(s.count[i]);
    n += s.count[i];
    slog += s.count[i] * s.log_value[i];
    if (u > 0) {
      const double k = std::round(s.value[i] / u);
      lo_edge.push_back(std::log((k - 0.5) * u));
      hi_edge.push_back(std::log((k + 0.5) * u));
    } else {
      lx.push_back(s.log_value[i]);
    }
  }
  if (w.size() < 3) return f;
  // Range of the normalisation: [a, b] continuous, the cells of kmin..kmax on the lattice.
  const double ra = u > 0 ? (std::max(1.0, std::ceil(a / u - 1e-9)) - 0.5) * u : a;
  const double rb = std::isinf(b) ? INFINITY : (u > 0 ? (std::floor(b / u + 1e-9) + 0.5) * u : b);
  auto norm = [&](double ls, double beta) {
    const double A = std::exp(beta * (std::log(ra) - ls));
    const double B = std::isinf(rb) ? INFINITY : std::exp(beta * (std::log(rb) - ls));
    return log_exp_diff(A, B);
  };
  // Negative log-likelihood per point in (ln scale, ln beta).
  auto nll = [&](double ls, double lb) {
    if (lb < std::log(1e-4) || lb > std::log(20.0) || std::abs(ls - std::log(a)) > 200)
      return 1e300;
    const double beta = std::exp(lb), ln = norm(ls, beta);
    if (!std::isfinite(ln)) return 1e300;
    double sum = 0;
    if (u > 0) {
      for (std::size_t i = 0; i < w.size(); ++i)
        sum += w[i] *
               log_exp_diff(std::exp(beta * (lo_edge[i] - ls)), std::exp(beta * (hi_edge[i] - ls)));
    } else {
      double sp = 0;
      for (std::size_t i = 0; i < w.size(); ++i) sp += w[i] * std::exp(beta * (lx[i] - ls));
      sum = n * (lb - ls) + (beta - 1) * (slog - n * ls) - sp;
    }
    if (!std::isfinite(sum)) return 1e300;
    return -sum / n + ln;
  };
  // Two starts (a clearly stretched law and one close to a power law); keep the better.
  double best = INFINITY, bls = 0, blb = 0;
  for (double beta0 : {0.5, 0.05}) {
    double ls = slog / n, lb = std::log(beta0);
    int it = 0;
    detail::nelder_mead_2d(nll, ls, lb, 0.5, 0.5, it);
    const double v = nll(ls, lb);
    if (v < best) {
      best = v;
      bls = ls;
      blb = lb;
    }
  }
  if (!(best < 1e299)) return f;
  f.scale = std::exp(bls);
  f.beta = std::exp(blb);
  f.log_norm = norm(bls, f.beta);
  f.ok = std::isfinite(f.log_norm);
  return f;
}

namespace {
// Discretised lognormal on the lattice k = x/u in [a, b]: Nelder-Mead over (mu, ln sigma),
// each evaluation one pass over the distinct values.
LognormalFit fit_lognormal_lattice(const Sample& s, double a, double b) {
  LognormalFit f;
  f.xmin = a;
  f.xmax = b;
  f.unit = s.lattice_unit;
  const double u = s.lattice_unit;
  const double kmin = std::max(1.0, std::ceil(a / u - 1e-9));
  const double kmax = std::isinf(b) ? INFINITY : std::floor(b / u + 1e-9);
  std::vector<double> k, w;
  for (std::size_t i = lower_index(s, a); i < upper_index(s, b); ++i)
    if (s.count[i] > 0) {
      k.push_back(std::round(s.value[i] / u));
      w.push_back(s.count[i]);
    }
  if (k.size() < 3) return f;
  double n = 0, m1 = 0, m2 = 0;
  for (std::size_t i = 0; i < k.size(); ++i) {
    double l = std::log(k[i] * u);
    n += w[i];
    m1 += w[i] * l;
    m2 += w[i] * l * l;
  }
  auto norm = [&](double mu, double sg) {
    double zb = std::isinf(kmax) ? INFINITY : (std::log((kmax + 0.5) * u) - mu) / sg;
    return log_gauss_mass((std::log((kmin - 0.5) * u) - mu) / sg, zb);
  };
  auto nll = [&](double mu, double lsg) {
    if (lsg < std::log(1e-3) || lsg > std::log(1e3) || std::abs(mu - std::log(kmin * u)) > 1e3)
      return 1e300;
    double sg = std::exp(lsg), ln = norm(mu, sg), sum = 0;
    if (!std::isfinite(ln)) return 1e300;
    for (std::size_t i = 0; i < k.size(); ++i) {
      double lp = log_gauss_mass((std::log((k[i] - 0.5) * u) - mu) / sg,
                                 (std::log((k[i] + 0.5) * u) - mu) / sg);
      if (!std::isfinite(lp)) return 1e300;
      sum += w[i] * lp;
    }
    return -(sum / n) + ln;
  };
  double mu = m1 / n, lsg = 0.5 * std::log(std::max(m2 / n - mu * mu, 1e-4));
  int it = 0;
  detail::nelder_mead_2d(nll, mu, lsg, 0.5, 0.3, it);
  if (nll(mu, lsg) >= 1e299) return f;
  f.mu = mu;
  f.sigma = std::exp(lsg);
  f.log_norm = norm(mu, f.sigma);
  f.ok = true;
  return f;
}

// Geometric law p(k) ∝ e^(-r k), r = rate u, on the integers in [kmin, kmax].
ExponentialFit fit_exponential_lattice(const Sample& s, double a, double b) {
  ExponentialFit f;
  f.xmin = a;
  f.xmax = b;
  f.unit = s.lattice_unit;
  const double u = s.lattice_unit;
  const double kmin = std::max(1.0, std::ceil(a / u - 1e-9));
  const double kmax = std::isinf(b) ? INFINITY : std::floor(b / u + 1e-9);
  double n = 0, ex = 0;  // Σ w, Σ w (k - kmin)
  for (std::size_t i = lower_index(s, a); i < upper_index(s, b); ++i)
    if (s.count[i] > 0) {
      n += s.count[i];
      ex += s.count[i] * (std::round(s.value[i] / u) - kmin);
    }
  if (n < 2 || !(ex > 0)) return f;
  // ln p(k) = -r (k - kmin) + ln(1 - e^-r) - ln(1 - e^(-r (kmax - kmin + 1)))
  auto lnorm = [&](double r) {
    double c = -std::log(-std::expm1(-r));
    if (std::isfinite(kmax)) c += std::log(-std::expm1(-r * (kmax - kmin + 1)));
    return c;
  };
  auto nll = [&](double lr) {
    double r = std::exp(lr);
    return r * ex / n + lnorm(r);
  };
  double r0 = std::log1p(n / ex);  // MLE without an upper bound: e^-r = m / (1 + m)
  double lr = std::log(r0);
  bool edge = false;
  if (std::isfinite(kmax)) detail::minimize_grid(nll, lr - 15, lr + 5, 80, lr, edge);
  double r = std::exp(lr);
  f.rate = r / u;
  f.log_norm = -r * kmin + lnorm(r);  // ln p = -r k - log_norm = -rate x - log_norm
  f.ok = std::isfinite(f.log_norm);
  return f;
}
}  // namespace

LognormalFit fit_lognormal(const Sample& s, double a, double b) {
  if (s.lattice_unit > 0) return fit_lognormal_lattice(s, a, b);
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
  if (s.lattice_unit > 0) return fit_exponential_lattice(s, a, b);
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
