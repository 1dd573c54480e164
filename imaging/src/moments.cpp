#include "fragkit/imaging/moments.hpp"

#include <algorithm>
#include <cmath>

namespace fragkit::imaging {

namespace {
// sum_{k=0}^{m} k^2 (0 for m < 0)
std::int64_t sum_sq(std::int64_t m) { return m < 0 ? 0 : m * (m + 1) * (2 * m + 1) / 6; }
}  // namespace

void MomentSums::add_run(std::int64_t y, std::int64_t x_begin, std::int64_t x_end) {
  const std::int64_t len = x_end - x_begin;
  if (len <= 0) return;
  const std::int64_t sum_x = (x_begin + x_end - 1) * len / 2;
  n += len;
  sx += sum_x;
  sy += y * len;
  sxx += sum_sq(x_end - 1) - sum_sq(x_begin - 1);
  syy += y * y * len;
  sxy += y * sum_x;
}

void MomentSums::add(const MomentSums& o) {
  n += o.n;
  sx += o.sx;
  sy += o.sy;
  sxx += o.sxx;
  syy += o.syy;
  sxy += o.sxy;
}

Shape shape_from_sums(const MomentSums& s, double x0, double y0) {
  Shape r;
  if (s.n <= 0) return r;
  const long double n = static_cast<long double>(s.n);
  const long double mx = s.sx / n, my = s.sy / n;
  // Central moments from exact integers: n^2 var = n sum(x^2) - (sum x)^2 (no cancellation).
  using I = __int128;
  const long double n2 = n * n;
  const long double cxx = static_cast<long double>(I(s.n) * s.sxx - I(s.sx) * s.sx) / n2;
  const long double cyy = static_cast<long double>(I(s.n) * s.syy - I(s.sy) * s.sy) / n2;
  const long double cxy = static_cast<long double>(I(s.n) * s.sxy - I(s.sx) * s.sy) / n2;
  r.area_px = static_cast<double>(s.n);
  r.cx_px = static_cast<double>(x0 + mx);
  r.cy_px = static_cast<double>(y0 + my);
  // Unit-square pixels: the variance of a uniform square of side 1 adds 1/12 per axis.
  const long double a = cxx + 1.0L / 12;
  const long double c = cyy + 1.0L / 12;
  const long double b = cxy;
  r.mu20_px2 = static_cast<double>(a);
  r.mu02_px2 = static_cast<double>(c);
  r.mu11_px2 = static_cast<double>(b);
  // Eigenvalues of [[a, b], [b, c]]; the inertia tensor [[c, -b], [-b, a]] has the same pair.
  const long double half_tr = (a + c) / 2;
  const long double disc = std::sqrt(((a - c) / 2) * ((a - c) / 2) + b * b);
  r.I1_px2 = static_cast<double>(half_tr + disc);
  r.I2_px2 = static_cast<double>(std::max(half_tr - disc, 0.0L));
  r.sqrt_I1_I2 = r.I2_px2 > 0 ? std::sqrt(r.I1_px2 / r.I2_px2) : 1.0;
  return r;
}

}  // namespace fragkit::imaging
