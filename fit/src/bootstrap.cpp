#include "fragkit/fit/bootstrap.hpp"

#include <fmt/format.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "draw.hpp"
#include "numeric.hpp"

namespace fragkit::fit {

namespace {

// Runs job(k, worker) for k in [0, n) on `threads` threads; job must be thread-safe.
template <class Job>
void parallel_for(std::size_t n, unsigned threads, Job job) {
  std::atomic<std::size_t> next{0};
  auto worker = [&](unsigned w) {
    for (std::size_t k; (k = next++) < n;) job(k, w);
  };
  unsigned t =
      std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(std::max<std::size_t>(n, 1))));
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < t; ++i) pool.emplace_back(worker, i);
  worker(0);
  for (auto& th : pool) th.join();
}

ModelFit safe_run(const Procedure& proc, const Sample& r) {
  try {
    return proc(r);
  } catch (...) {
    return {};  // a resample the procedure refuses counts as unusable
  }
}

}  // namespace

std::string bootstrap_ci(const Sample& s, const Procedure& proc, ModelFit& fit,
                         const BootstrapOptions& o) {
  if (o.resamples == 0 || !fit.usable()) return {};
  detail::Stopwatch clock;
  std::vector<std::uint32_t> rank;  // data point -> index of its distinct value
  rank.reserve(static_cast<std::size_t>(s.total));
  for (std::size_t i = 0; i < s.distinct(); ++i)
    for (double c = 0; c < s.count[i]; c += 1) rank.push_back(static_cast<std::uint32_t>(i));
  const unsigned long n = static_cast<unsigned long>(rank.size());
  std::vector<double> tau(o.resamples, NAN);
  unsigned threads = std::max(1u, o.threads);
  std::vector<Sample> scratch(threads, s);
  parallel_for(o.resamples, threads, [&](std::size_t k, unsigned w) {
    Sample& r = scratch[w];
    detail::Rng rng(o.seed, k);
    std::fill(r.count.begin(), r.count.end(), 0.0);
    for (unsigned long t = 0; t < n; ++t) r.count[rank[gsl_rng_uniform_int(rng.get(), n)]] += 1;
    ModelFit f = safe_run(proc, r);
    if (f.usable() && std::isfinite(f.tau)) tau[k] = f.tau;
  });
  std::vector<double> ok;
  for (double t : tau)
    if (std::isfinite(t)) ok.push_back(t);
  fit.n_boot = ok.size();
  fit.boot_seconds = clock.seconds();
  if (ok.size() < 2)
    return fmt::format("{}: only {} of {} bootstrap resamples gave a usable fit",
                       to_string(fit.model), ok.size(), o.resamples);
  std::sort(ok.begin(), ok.end());
  fit.ci_low = gsl_stats_quantile_from_sorted_data(ok.data(), 1, ok.size(), 0.025);
  fit.ci_high = gsl_stats_quantile_from_sorted_data(ok.data(), 1, ok.size(), 0.975);
  fit.boot_err = gsl_stats_sd(ok.data(), 1, ok.size());
  std::string warn;
  if (static_cast<double>(ok.size()) < 0.9 * static_cast<double>(o.resamples))
    warn = fmt::format("{}: only {} of {} bootstrap resamples gave a usable fit",
                       to_string(fit.model), ok.size(), o.resamples);
  double ratio = fit.boot_err / fit.tau_err;
  if (std::isfinite(ratio) && (ratio > 1.5 || ratio < 1 / 1.5)) {
    if (!warn.empty()) warn += "; ";
    warn += fmt::format(
        "{}: bootstrap error {:.3g} and Fisher error {:.3g} disagree (ratio {:.2f}); "
        "the bootstrap one includes the choice of xmin",
        to_string(fit.model), fit.boot_err, fit.tau_err, ratio);
  }
  return warn;
}

std::string goodness_of_fit(const Sample& s, const Procedure& proc, ModelFit& fit,
                            const BootstrapOptions& o) {
  if (o.resamples == 0 || !fit.usable() || !std::isfinite(fit.ks)) return {};
  detail::Stopwatch clock;
  std::vector<double> outside;  // data outside [xmin, xmax], resampled as they are
  for (std::size_t i = 0; i < s.distinct(); ++i)
    if (s.value[i] < fit.xmin || s.value[i] > fit.xmax)
      for (double c = 0; c < s.count[i]; c += 1) outside.push_back(s.value[i]);
  const std::size_t n = static_cast<std::size_t>(s.total);
  const double p_tail = fit.n_tail / s.total;
  std::vector<int> hit(o.resamples, -1);
  std::atomic<bool> sampler_failed{false};
  parallel_for(o.resamples, o.threads, [&](std::size_t k, unsigned) {
    detail::Rng rng(o.seed ^ 0x5bd1e995ULL, k);
    thread_local std::vector<double> v;  // reused: thousands of samples of one size
    thread_local Sample r;
    v.resize(n);
    for (auto& x : v) {
      if (outside.empty() || gsl_rng_uniform(rng.get()) < p_tail) {
        x = detail::draw(fit, s.lattice_unit, rng.get());
        if (!std::isfinite(x)) {
          sampler_failed = true;
          return;
        }
      } else {
        x = outside[gsl_rng_uniform_int(rng.get(), static_cast<unsigned long>(outside.size()))];
      }
    }
    make_sample_into(v, r);
    r.lattice_unit = s.lattice_unit;
    ModelFit f = safe_run(proc, r);
    // A synthetic sample the upper-end guard refuses still has its fit and KS distance.
    if ((f.usable() || f.status == FitStatus::not_applicable) && std::isfinite(f.ks))
      hit[k] = f.ks >= fit.ks;
  });
  fit.gof_seconds = clock.seconds();
  if (sampler_failed)
    return fmt::format(
        "{}: goodness of fit not computed: the fitted model (tau = {:.3g}) cannot be sampled",
        to_string(fit.model), fit.tau);
  std::size_t used = 0, above = 0;
  for (int h : hit)
    if (h >= 0) {
      ++used;
      above += static_cast<std::size_t>(h);
    }
  fit.n_gof = used;
  if (used == 0)
    return fmt::format("{}: no synthetic sample gave a usable fit", to_string(fit.model));
  fit.p_value = static_cast<double>(above) / static_cast<double>(used);
  return {};
}

}  // namespace fragkit::fit
