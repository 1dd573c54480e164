#include "draw.hpp"

#include <gsl/gsl_randist.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "numeric.hpp"

namespace fragkit::fit::detail {

Rng::Rng(unsigned long long seed, unsigned long long stream) : r_(gsl_rng_alloc(gsl_rng_mt19937)) {
  // splitmix64 of (seed, stream): independent, reproducible streams per bootstrap resample.
  unsigned long long z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  gsl_rng_set(r_, static_cast<unsigned long>(z));
}
Rng::~Rng() { gsl_rng_free(r_); }

namespace {

double uniform_pos(gsl_rng* r) { return gsl_rng_uniform_pos(r); }

double draw_pure(double tau, double xmin, gsl_rng* r) {
  return xmin * std::pow(uniform_pos(r), -1 / (tau - 1));  // inverse CDF
}

double draw_bounded(double tau, double a, double b, gsl_rng* r) {
  double L = std::log(b / a), s = 1 - tau, U = uniform_pos(r), u;
  if (std::abs(s * L) < 1e-10)
    u = U * L;
  else if (s > 0)
    u = L + std::log(U + (1 - U) * std::exp(-s * L)) / s;
  else
    u = std::log1p(U * std::expm1(s * L)) / s;
  return a * std::exp(u);
}

double draw_cutoff(double tau, double lambda, double xmin, gsl_rng* r) {
  for (int it = 0; it < 10000000; ++it) {
    if (tau > 1) {
      double x = draw_pure(tau, xmin, r);
      if (uniform_pos(r) <= std::exp(-lambda * (x - xmin))) return x;
    } else if (tau >= 0) {
      double x = xmin + gsl_ran_exponential(r, 1 / lambda);
      if (uniform_pos(r) <= std::pow(x / xmin, -tau)) return x;
    } else {
      return NAN;
    }
  }
  return NAN;
}

// Discrete pure power law on k >= kmin by rejection from floor of a continuous Pareto:
// accept k with probability r(k)/r(kmin), r(k) = k^-tau / ∫_k^{k+1} y^-tau dy (decreasing).
double draw_discrete_pure(double tau, double kmin, gsl_rng* r) {
  auto ratio = [tau](double k) {
    return std::pow(k, -tau) * (tau - 1) / (std::pow(k, 1 - tau) - std::pow(k + 1, 1 - tau));
  };
  double r0 = ratio(kmin);
  for (int it = 0; it < 10000000; ++it) {
    double k = std::floor(draw_pure(tau, kmin, r));
    if (!std::isfinite(k) || k > 1e15) continue;
    if (uniform_pos(r) * r0 <= ratio(k)) return k;
  }
  return NAN;
}

// Inverse CDF on a table for bounded discrete laws (cached per parameter set and thread).
double draw_discrete_table(double tau, double lam, double kmin, double kmax, gsl_rng* r) {
  thread_local std::vector<double> cdf;
  thread_local double key[4] = {NAN, NAN, NAN, NAN};
  if (!(key[0] == tau && key[1] == lam && key[2] == kmin && key[3] == kmax)) {
    cdf.clear();
    double t0 = -tau * std::log(kmin) - lam * kmin, c = 0;
    for (double k = kmin; k <= kmax; k += 1) {
      c += std::exp(-tau * std::log(k) - lam * k - t0);
      cdf.push_back(c);
    }
    for (double& v : cdf) v /= c;
    key[0] = tau;
    key[1] = lam;
    key[2] = kmin;
    key[3] = kmax;
  }
  double U = uniform_pos(r);
  std::size_t i =
      static_cast<std::size_t>(std::lower_bound(cdf.begin(), cdf.end(), U) - cdf.begin());
  if (i >= cdf.size()) i = cdf.size() - 1;
  return kmin + static_cast<double>(i);
}

double draw_discrete_cutoff(double tau, double lam, double kmin, gsl_rng* r) {
  for (int it = 0; it < 10000000; ++it) {
    if (tau > 1) {
      double k = draw_discrete_pure(tau, kmin, r);
      if (uniform_pos(r) <= std::exp(-lam * (k - kmin))) return k;
    } else if (tau >= 0) {
      double k = kmin + static_cast<double>(gsl_ran_geometric(r, -std::expm1(-lam))) - 1;
      if (uniform_pos(r) <= std::pow(k / kmin, -tau)) return k;
    } else {
      return NAN;
    }
  }
  return NAN;
}

}  // namespace

double draw(const ModelFit& f, double unit, gsl_rng* rng) {
  if (!f.discrete) {
    switch (f.model) {
      case Model::powerlaw:
        return draw_pure(f.tau, f.xmin, rng);
      case Model::truncated:
        return draw_bounded(f.tau, f.xmin, f.xmax, rng);
      case Model::cutoff:
        return draw_cutoff(f.tau, f.lambda, f.xmin, rng);
    }
    return NAN;
  }
  double kmin = std::max(1.0, std::ceil(f.xmin / unit - 1e-9));
  switch (f.model) {
    case Model::powerlaw:
      return unit * draw_discrete_pure(f.tau, kmin, rng);
    case Model::truncated: {
      double kmax = std::floor(f.xmax / unit + 1e-9);
      if (kmax - kmin > 2e6) return NAN;
      return unit * draw_discrete_table(f.tau, 0, kmin, kmax, rng);
    }
    case Model::cutoff:
      return unit * draw_discrete_cutoff(f.tau, f.lambda * unit, kmin, rng);
  }
  return NAN;
}

}  // namespace fragkit::fit::detail
