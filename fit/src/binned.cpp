#include "fragkit/fit/binned.hpp"

#include <fmt/format.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_histogram.h>

#include <cmath>
#include <memory>

#include "fragkit/error.hpp"
#include "numeric.hpp"

namespace fragkit::fit {

BinnedDistribution log_binned(const Sample& s, double bins_per_decade, double x_low) {
  if (!(bins_per_decade > 0 && bins_per_decade <= 1000))
    throw Error::parameter("log_binned", "bins_per_decade", bins_per_decade,
                           "0 < bins_per_decade <= 1000");
  BinnedDistribution b;
  b.n_total = s.total;
  std::size_t first = lower_index(s, x_low);
  if (first >= s.distinct()) return b;
  double lo = s.value[first], hi = s.value.back();
  std::size_t nb = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(std::log10(hi / lo) * bins_per_decade + 1e-9)));
  std::vector<double> edges(nb + 1);
  for (std::size_t k = 0; k <= nb; ++k)
    edges[k] = lo * std::pow(10.0, static_cast<double>(k) / bins_per_decade);
  if (edges[nb] <= hi) edges[nb] = hi * (1 + 1e-12);  // gsl bins are [lo, hi)
  std::unique_ptr<gsl_histogram, decltype(&gsl_histogram_free)> h(gsl_histogram_alloc(nb),
                                                                  &gsl_histogram_free);
  if (!h || gsl_histogram_set_ranges(h.get(), edges.data(), nb + 1) != GSL_SUCCESS)
    throw Error::numerical(
        "log_binned",
        fmt::format("cannot set {} logarithmic bins from {:.6g} to {:.6g}", nb, lo, hi));
  for (std::size_t i = first; i < s.distinct(); ++i)
    if (s.count[i] > 0 && gsl_histogram_accumulate(h.get(), s.value[i], s.count[i]) != GSL_SUCCESS)
      throw Error::numerical("log_binned",
                             fmt::format("value {:.6g} fell outside the bins", s.value[i]));
  for (std::size_t k = 0; k < nb; ++k) {
    double a, c;
    gsl_histogram_get_range(h.get(), k, &a, &c);
    double n = gsl_histogram_get(h.get(), k);
    b.lo.push_back(a);
    b.hi.push_back(c);
    b.center.push_back(std::sqrt(a * c));
    b.count.push_back(n);
    // F(m) as the paper plots it; for lattice data the width is the lattice points it holds.
    double width = c - a;
    if (s.lattice_unit > 0)
      width = s.lattice_unit *
              (std::ceil(c / s.lattice_unit - 1e-9) - std::ceil(a / s.lattice_unit - 1e-9));
    b.density.push_back(width > 0 ? n / (s.total * width) : 0.0);
  }
  return b;
}

BinnedFit fit_binned(const BinnedDistribution& b, double x_low, double x_high, double min_count) {
  detail::Stopwatch clock;
  BinnedFit f;
  f.x_low = x_low;
  f.x_high = x_high;
  std::vector<double> x, y, w;
  for (std::size_t k = 0; k < b.center.size(); ++k) {
    if (b.center[k] < x_low || b.center[k] > x_high || b.count[k] < min_count ||
        !(b.density[k] > 0))
      continue;
    x.push_back(std::log(b.center[k]));
    y.push_back(std::log(b.density[k]));
    w.push_back(b.count[k]);  // Var(ln F) ≈ 1/count (Poisson)
  }
  f.bins = x.size();
  if (x.size() < 3) {
    f.message = fmt::format("only {} bins with >= {} points in [{:.6g}, {:.6g}]; need 3", x.size(),
                            min_count, x_low, x_high);
    return f;
  }
  double c0, c1, cov00, cov01, cov11, chisq;
  if (gsl_fit_wlinear(x.data(), 1, w.data(), 1, y.data(), 1, x.size(), &c0, &c1, &cov00, &cov01,
                      &cov11, &chisq) != GSL_SUCCESS) {
    f.message = "gsl_fit_wlinear failed";
    return f;
  }
  f.ok = true;
  f.tau = -c1;
  f.tau_err = std::sqrt(cov11);
  f.intercept = c0;
  f.seconds = clock.seconds();
  return f;
}

}  // namespace fragkit::fit
