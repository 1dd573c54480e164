// Bootstrap of the whole fitting procedure (xmin choice included): confidence intervals by
// resampling the data, and Clauset's semi-parametric goodness-of-fit p-value. Seeded per
// resample, so results do not depend on the number of threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>

#include "fragkit/fit/model.hpp"
#include "fragkit/fit/sample.hpp"

namespace fragkit::fit {

/// The procedure that is repeated on each resample: sample -> fit (with its own xmin choice).
using Procedure = std::function<ModelFit(const Sample&)>;

/// Bootstrap settings.
struct BootstrapOptions {
  std::size_t resamples = 0;  ///< number of resamples (0 = none)
  std::uint64_t seed = 1;     ///< base seed; resample r uses stream r
  unsigned threads = 2;       ///< worker threads (std::thread)
};

/// Resamples s with replacement `resamples` times, reruns `proc` on each and fills
/// fit.ci_low/ci_high (2.5 and 97.5 % percentiles of tau), boot_err, n_boot, boot_seconds.
/// Returns a warning (empty if none) when the bootstrap and Fisher errors differ by more
/// than a factor 1.5, or when fewer than 90 % of the resamples gave a usable fit.
std::string bootstrap_ci(const Sample& s, const Procedure& proc, ModelFit& fit,
                         const BootstrapOptions& o);

/// Semi-parametric goodness of fit (Clauset et al. 2009, §4.1): each synthetic sample has
/// s.total points; each point is drawn from the fitted model with probability n_tail/n and
/// otherwise resampled from the data below xmin; the whole procedure is rerun and
/// p = fraction of synthetic KS distances >= the observed one. Fills fit.p_value, n_gof,
/// gof_seconds; returns a warning (empty if none).
std::string goodness_of_fit(const Sample& s, const Procedure& proc, ModelFit& fit,
                            const BootstrapOptions& o);

}  // namespace fragkit::fit
