#include "fragkit/studies/disc_union.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <utility>

#include "fragkit/error.hpp"

namespace fragkit::studies {

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

// Neighbours of every disc: a uniform grid of cells of the largest diameter.
class DiscGrid {
 public:
  explicit DiscGrid(std::span<const Disc> d) : discs_(d) {
    for (const auto& c : d) cell_ = std::max(cell_, 2 * c.r);
    if (cell_ <= 0) cell_ = 1;
    for (std::size_t i = 0; i < d.size(); ++i)
      if (d[i].r > 0) cells_[key(ix(d[i].x), ix(d[i].y))].push_back(i);
  }
  // Calls f(j) for every disc j != i whose cell is adjacent to i's (every disc that can touch i).
  template <class F>
  void for_neighbours(std::size_t i, F&& f) const {
    const std::int64_t cx = ix(discs_[i].x), cy = ix(discs_[i].y);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (std::size_t j : it->second)
          if (j != i) f(j);
      }
  }

 private:
  std::int64_t ix(double v) const { return static_cast<std::int64_t>(std::floor(v / cell_)); }
  static std::uint64_t key(std::int64_t a, std::int64_t b) {
    return (static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ull) ^ static_cast<std::uint64_t>(b);
  }
  std::span<const Disc> discs_;
  double cell_ = 0;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

std::vector<BoundaryArc> union_boundary(std::span<const Disc> discs) {
  std::vector<BoundaryArc> arcs;
  const DiscGrid grid(discs);
  std::vector<std::pair<double, double>> covered;
  for (std::size_t i = 0; i < discs.size(); ++i) {
    const Disc& a = discs[i];
    if (!(a.r > 0)) continue;
    covered.clear();
    bool inside = false;
    grid.for_neighbours(i, [&](std::size_t j) {
      if (inside) return;
      const Disc& b = discs[j];
      const double dx = b.x - a.x, dy = b.y - a.y, d2 = dx * dx + dy * dy, rr = a.r + b.r;
      if (d2 >= rr * rr) return;  // apart (or tangent)
      const double d = std::sqrt(d2);
      if (d + a.r <= b.r) {  // a inside b
        if (d + a.r < b.r || j < i || a.r < b.r)
          inside = true;  // identical discs: the lower index stays
        return;
      }
      if (d + b.r <= a.r) return;  // b inside a
      // the arc of a inside b: centred on the direction to b, half-width from the cosine rule
      const double c = std::clamp((a.r * a.r + d * d - b.r * b.r) / (2 * a.r * d), -1.0, 1.0);
      const double half = std::acos(c), mid = std::atan2(dy, dx);
      double lo = mid - half;
      lo = std::fmod(lo, kTwoPi);
      if (lo < 0) lo += kTwoPi;
      const double hi = lo + 2 * half;
      if (hi <= kTwoPi) {
        covered.emplace_back(lo, hi);
      } else {
        covered.emplace_back(lo, kTwoPi);
        covered.emplace_back(0.0, hi - kTwoPi);
      }
    });
    if (inside) continue;
    if (covered.empty()) {
      arcs.push_back({i, 0.0, kTwoPi});
      continue;
    }
    std::sort(covered.begin(), covered.end());
    // merge, then the gaps are the uncovered arcs; a gap across 0 is one arc
    std::vector<std::pair<double, double>> merged;
    for (const auto& c : covered) {
      if (!merged.empty() && c.first <= merged.back().second)
        merged.back().second = std::max(merged.back().second, c.second);
      else
        merged.push_back(c);
    }
    const std::size_t m = merged.size();
    for (std::size_t k = 0; k + 1 < m; ++k)
      if (merged[k + 1].first > merged[k].second)
        arcs.push_back({i, merged[k].second, merged[k + 1].first});
    const double wrap_lo = merged[m - 1].second, wrap_hi = merged[0].first + kTwoPi;
    if (wrap_hi > wrap_lo) arcs.push_back({i, wrap_lo, wrap_hi});
  }
  return arcs;
}

namespace {

// Integrals over [t0, t1] of cos^p sin^q (u = cos, v = sin), in closed form.
struct TrigIntegrals {
  double d, u, v, uu, vv, uv, uuu, vvv, uuv, uuuu, vvvv, uuuv;
  TrigIntegrals(double t0, double t1) {
    const double c0 = std::cos(t0), s0 = std::sin(t0), c1 = std::cos(t1), s1 = std::sin(t1);
    const double s20 = std::sin(2 * t0), s21 = std::sin(2 * t1), s40 = std::sin(4 * t0),
                 s41 = std::sin(4 * t1);
    d = t1 - t0;
    u = s1 - s0;
    v = c0 - c1;
    uu = d / 2 + (s21 - s20) / 4;
    vv = d / 2 - (s21 - s20) / 4;
    uv = (s1 * s1 - s0 * s0) / 2;
    uuu = u - (s1 * s1 * s1 - s0 * s0 * s0) / 3;
    vvv = v + (c1 * c1 * c1 - c0 * c0 * c0) / 3;
    uuv = -(c1 * c1 * c1 - c0 * c0 * c0) / 3;
    uuuu = 3 * d / 8 + (s21 - s20) / 4 + (s41 - s40) / 32;
    vvvv = 3 * d / 8 - (s21 - s20) / 4 + (s41 - s40) / 32;
    uuuv = -(c1 * c1 * c1 * c1 - c0 * c0 * c0 * c0) / 4;
  }
};

}  // namespace

DiscUnionMoments union_moments(std::span<const Disc> discs) {
  return union_moments(discs, union_boundary(discs));
}

DiscUnionMoments union_moments(std::span<const Disc> discs, std::span<const BoundaryArc> arcs) {
  if (arcs.empty()) throw Error::data("disc union", "no disc with a positive radius");
  // origin near the middle keeps the sums well conditioned
  double ox = 0, oy = 0;
  std::size_t n = 0;
  for (const auto& d : discs)
    if (d.r > 0) ox += d.x, oy += d.y, ++n;
  ox /= double(n), oy /= double(n);
  double A = 0, Sx = 0, Sy = 0, Sxx = 0, Syy = 0, Sxy = 0;
  for (const auto& arc : arcs) {
    const Disc& d = discs[arc.disc];
    const double a = d.x - ox, b = d.y - oy, r = d.r;
    const TrigIntegrals I(arc.t0, arc.t1);
    // Green's theorem, x = a + r cos t, y = b + r sin t (counter-clockwise):
    A += 0.5 * (r * r * I.d + a * r * I.u + b * r * I.v);              // 1/2 oint (x dy - y dx)
    Sx += 0.5 * r * (a * a * I.u + 2 * a * r * I.uu + r * r * I.uuu);  // oint x^2/2 dy
    Sy += 0.5 * r * (b * b * I.v + 2 * b * r * I.vv + r * r * I.vvv);  // -oint y^2/2 dx
    Sxx += r *
           (a * a * a * I.u + 3 * a * a * r * I.uu + 3 * a * r * r * I.uuu + r * r * r * I.uuuu) /
           3;  // oint x^3/3 dy
    Syy += r *
           (b * b * b * I.v + 3 * b * b * r * I.vv + 3 * b * r * r * I.vvv + r * r * r * I.vvvv) /
           3;  // -oint y^3/3 dx
    Sxy += 0.5 * r *
           (a * a * b * I.u + a * a * r * I.uv + 2 * a * b * r * I.uu + 2 * a * r * r * I.uuv +
            b * r * r * I.uuu + r * r * r * I.uuuv);  // oint x^2 y/2 dy
  }
  if (!(A > 0))
    throw Error::numerical("disc union", fmt::format("area {} of {} discs is not positive", A, n));
  DiscUnionMoments m;
  m.area = A;
  const double mx = Sx / A, my = Sy / A;
  m.cx = ox + mx, m.cy = oy + my;
  m.ixx = std::max(0.0, Sxx / A - mx * mx);
  m.iyy = std::max(0.0, Syy / A - my * my);
  m.ixy = Sxy / A - mx * my;
  const double tr = m.ixx + m.iyy, det = m.ixx * m.iyy - m.ixy * m.ixy;
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
  m.i1 = tr / 2 + disc;
  m.i2 = std::max(0.0, tr / 2 - disc);
  m.sqrt_i1_i2 = m.i2 > 0 ? std::sqrt(m.i1 / m.i2) : std::numeric_limits<double>::infinity();
  return m;
}

std::vector<double> union_coverage(std::span<const Disc> discs, std::int64_t x0, std::int64_t y0,
                                   int width, int height) {
  return union_coverage(discs, union_boundary(discs), x0, y0, width, height);
}

std::vector<double> union_coverage(std::span<const Disc> discs, std::span<const BoundaryArc> arcs,
                                   std::int64_t x0, std::int64_t y0, int width, int height) {
  if (width <= 0 || height <= 0)
    throw Error::data("disc union",
                      fmt::format("coverage window of {} x {} pixels", width, height));
  std::vector<double> cov(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0.0);
  // local frame: the window's corner at the origin (integer shift: exact)
  std::vector<Disc> d(discs.begin(), discs.end());
  for (auto& c : d) {
    c.x -= double(x0), c.y -= double(y0);
    if (c.r > 0 && (c.x - c.r < 0 || c.y - c.r < 0 || c.x + c.r > width || c.y + c.r > height))
      throw Error::data(
          "disc union",
          fmt::format("disc at ({}, {}) radius {} leaves the {} x {} window at ({}, {})",
                      c.x + double(x0), c.y + double(y0), c.r, width, height, x0, y0));
  }
  auto at = [&](std::int64_t i, std::int64_t j) -> double& {
    return cov[static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
               static_cast<std::size_t>(i)];
  };
  // 1. right edges: the union's intervals on every vertical grid line X = 1 .. width
  std::vector<std::vector<std::pair<double, double>>> lines(static_cast<std::size_t>(width) + 1);
  for (const auto& c : d) {
    if (!(c.r > 0)) continue;
    const auto first = static_cast<std::int64_t>(std::floor(c.x - c.r)) + 1;
    const auto last = static_cast<std::int64_t>(std::ceil(c.x + c.r)) - 1;
    for (std::int64_t X = std::max<std::int64_t>(first, 1);
         X <= std::min<std::int64_t>(last, width); ++X) {
      const double h2 = c.r * c.r - (double(X) - c.x) * (double(X) - c.x);
      if (h2 <= 0) continue;
      const double h = std::sqrt(h2);
      lines[static_cast<std::size_t>(X)].emplace_back(c.y - h, c.y + h);
    }
  }
  for (std::int64_t X = 1; X <= width; ++X) {
    auto& iv = lines[static_cast<std::size_t>(X)];
    if (iv.empty()) continue;
    std::sort(iv.begin(), iv.end());
    double lo = iv[0].first, hi = iv[0].second;
    auto flush = [&](double l, double h) {
      const std::int64_t i = X - 1;  // the line is the right edge of column X - 1
      if (i >= width) return;
      for (auto j = static_cast<std::int64_t>(std::floor(l)); double(j) < h && j < height; ++j) {
        if (j < 0) continue;
        const double len = std::min(h, double(j + 1)) - std::max(l, double(j));
        if (len > 0) at(i, j) += len;
      }
    };
    for (std::size_t k = 1; k < iv.size(); ++k) {
      if (iv[k].first <= hi) {
        hi = std::max(hi, iv[k].second);
      } else {
        flush(lo, hi);
        lo = iv[k].first, hi = iv[k].second;
      }
    }
    flush(lo, hi);
  }
  // 2. boundary arcs cut at every grid line; each piece lies in one pixel and adds
  //    oint (x - i) dy = r (a - i) int cos + r^2 int cos^2
  std::vector<double> cuts;
  for (const auto& arc : arcs) {
    const Disc& c = d[arc.disc];
    cuts.clear();
    cuts.push_back(arc.t0);
    cuts.push_back(arc.t1);
    auto add_cut = [&](double t) {  // t in (-2 pi, 2 pi]: every copy t + 2 pi k inside the arc
      for (int k = -1; k <= 2; ++k) {
        const double tk = t + kTwoPi * k;
        if (tk > arc.t0 && tk < arc.t1) cuts.push_back(tk);
      }
    };
    for (auto X = static_cast<std::int64_t>(std::floor(c.x - c.r)) + 1; double(X) < c.x + c.r;
         ++X) {
      const double t = std::acos(std::clamp((double(X) - c.x) / c.r, -1.0, 1.0));
      add_cut(t);
      add_cut(-t);
    }
    for (auto Y = static_cast<std::int64_t>(std::floor(c.y - c.r)) + 1; double(Y) < c.y + c.r;
         ++Y) {
      const double t = std::asin(std::clamp((double(Y) - c.y) / c.r, -1.0, 1.0));
      add_cut(t);
      add_cut(std::numbers::pi - t);
    }
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      const double t0 = cuts[k], t1 = cuts[k + 1];
      if (!(t1 > t0)) continue;
      const double tm = 0.5 * (t0 + t1);
      auto i = static_cast<std::int64_t>(std::floor(c.x + c.r * std::cos(tm)));
      auto j = static_cast<std::int64_t>(std::floor(c.y + c.r * std::sin(tm)));
      i = std::clamp<std::int64_t>(i, 0, width - 1);
      j = std::clamp<std::int64_t>(j, 0, height - 1);
      const double u = std::sin(t1) - std::sin(t0);
      const double uu = (t1 - t0) / 2 + (std::sin(2 * t1) - std::sin(2 * t0)) / 4;
      at(i, j) += c.r * (c.x - double(i)) * u + c.r * c.r * uu;
    }
  }
  for (auto& v : cov) v = std::clamp(v, 0.0, 1.0);  // rounding only
  return cov;
}

}  // namespace fragkit::studies
