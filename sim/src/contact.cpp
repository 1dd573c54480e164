#include "fragkit/sim/contact.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fragkit::sim {

ContactLaw ContactLaw::from_scene(const ContactParams& c, const WallParams& w) {
  ContactLaw law;
  const double a = (1.0 - c.poisson_ratio * c.poisson_ratio) / c.youngs_modulus;
  const double b = (1.0 - w.poisson_ratio * w.poisson_ratio) / w.youngs_modulus;
  law.e_star_pair = 1.0 / (2.0 * a);
  law.e_star_wall = 1.0 / (a + b);
  law.normal_damping = c.normal_damping;
  law.friction = c.friction_coefficient;
  law.tangential_damping = c.tangential_damping;
  return law;
}

namespace {

// The cell grid of a neighbour-list build: origin [m], cell edge [m], cells along x, y, z.
struct CellGrid {
  V3 lo;
  double h;
  std::int64_t nx, ny, nz;
};

CellGrid cell_grid(const ParticleState& s, double skin) {
  const std::size_t n = s.size();
  double rmax = 0.0;
  V3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
        std::numeric_limits<double>::max()};
  V3 hi{-lo.x, -lo.y, -lo.z};
  for (std::size_t i = 0; i < n; ++i) {
    rmax = std::max(rmax, s.radius[i]);
    lo = {std::min(lo.x, s.x[i].x), std::min(lo.y, s.x[i].y), std::min(lo.z, s.x[i].z)};
    hi = {std::max(hi.x, s.x[i].x), std::max(hi.y, s.x[i].y), std::max(hi.z, s.x[i].z)};
  }
  // Cell edge >= the largest search distance; grown when fragments spread so the grid
  // never exceeds ~8 cells per particle.
  double h = 2.0 * rmax + skin;
  const V3 ext = hi - lo;
  auto cells_for = [&](double hh) {
    return (std::floor(ext.x / hh) + 1) * (std::floor(ext.y / hh) + 1) *
           (std::floor(ext.z / hh) + 1);
  };
  while (cells_for(h) > 8.0 * static_cast<double>(n) + 64.0) h *= 1.25;
  const std::int64_t nx = static_cast<std::int64_t>(std::floor(ext.x / h)) + 1;
  const std::int64_t ny = static_cast<std::int64_t>(std::floor(ext.y / h)) + 1;
  const std::int64_t nz = static_cast<std::int64_t>(std::floor(ext.z / h)) + 1;
  return {lo, h, nx, ny, nz};
}

}  // namespace

void NeighbourList::build(const ParticleState& s, int threads) {
  const std::size_t n = s.size();
  ++builds_;
  x_ref_.assign(s.x.begin(), s.x.end());
  pi_.clear();
  pj_.clear();
  if (pi_.capacity() == 0) {  // first build: room for ~8 pairs a particle, grown on demand
    pi_.reserve(8 * n);
    pj_.reserve(8 * n);
  }
  if (n < 2) return;
  const CellGrid g = cell_grid(s, skin_);
  const V3 lo = g.lo;
  const double h = g.h;
  const std::int64_t nx = g.nx, ny = g.ny, nz = g.nz;
  const std::int64_t ncell = nx * ny * nz;
  cell_of_.resize(n);
  cell_start_.assign(static_cast<std::size_t>(ncell + 1), 0);
  auto coord = [&](double v, double l, std::int64_t nmax) {
    return std::min<std::int64_t>(static_cast<std::int64_t>((v - l) / h), nmax - 1);
  };
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t c = (coord(s.x[i].z, lo.z, nz) * ny + coord(s.x[i].y, lo.y, ny)) * nx +
                           coord(s.x[i].x, lo.x, nx);
    cell_of_[i] = static_cast<std::int32_t>(c);
    ++cell_start_[static_cast<std::size_t>(c) + 1];
  }
  for (std::int64_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(n);
  {
    std::vector<std::int32_t>& fill = pi_;  // reuse as a cursor buffer
    fill.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted_[fill[cell_of_[i]]++] = static_cast<std::int32_t>(i);
    fill.clear();
  }
  // pairs of the particles [first, last) in ascending order of i, handed to emit(i, j)
  auto search = [&](std::size_t first, std::size_t last, auto&& emit) {
    for (std::size_t i = first; i < last; ++i) {
      const std::int64_t c = cell_of_[i];
      const std::int64_t cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
      const V3 xi = s.x[i];
      for (std::int64_t dz = -1; dz <= 1; ++dz) {
        const std::int64_t z = cz + dz;
        if (z < 0 || z >= nz) continue;
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          const std::int64_t y = cy + dy;
          if (y < 0 || y >= ny) continue;
          // the three cells x-1 .. x+1 of this row are consecutive in sorted_
          const std::int64_t row = (z * ny + y) * nx;
          const std::int32_t k0 = cell_start_[row + std::max<std::int64_t>(cx - 1, 0)];
          const std::int32_t k1 = cell_start_[row + std::min<std::int64_t>(cx + 1, nx - 1) + 1];
          for (std::int32_t k = k0; k < k1; ++k) {
            const std::int32_t j = sorted_[k];
            if (j <= static_cast<std::int32_t>(i)) continue;
            const double cut = s.radius[i] + s.radius[j] + skin_;
            if (norm2(s.x[j] - xi) < cut * cut) emit(static_cast<std::int32_t>(i), j);
          }
        }
      }
    }
  };
  auto to_list = [this](std::int32_t i, std::int32_t j) {
    pi_.push_back(i);
    pj_.push_back(j);
  };
  const int nt = threads > 1 && n >= 1024 ? threads : 1;
  if (nt == 1) {
    search(0, n, to_list);
    return;
  }
  // every range into its own buffer (j of each pair, preceded by -(i + 1) where i
  // changes: ~4 bytes a pair), then copied into place in parallel: the serial order
  range_pairs_.resize(static_cast<std::size_t>(nt));
  range_count_.assign(static_cast<std::size_t>(nt) + 1, 0);
#pragma omp parallel num_threads(nt)
  {
    for (int t = omp_get_thread_num(); t < nt; t += omp_get_num_threads()) {
      const std::size_t first = n * t / nt, last = n * (t + 1) / nt;
      auto& buf = range_pairs_[t];
      buf.clear();
      std::int32_t current = -1;
      std::size_t count = 0;
      search(first, last, [&buf, &current, &count](std::int32_t i, std::int32_t j) {
        if (i != current) buf.push_back(-(i + 1)), current = i;
        buf.push_back(j);
        ++count;
      });
      range_count_[t + 1] = count;
    }
#pragma omp barrier
#pragma omp single
    {
      for (int t = 0; t < nt; ++t) range_count_[t + 1] += range_count_[t];
      pi_.resize(range_count_[nt]);
      pj_.resize(range_count_[nt]);
    }
    for (int t = omp_get_thread_num(); t < nt; t += omp_get_num_threads()) {
      std::size_t p = range_count_[t];
      std::int32_t i = 0;
      for (const std::int32_t v : range_pairs_[t])
        if (v < 0)
          i = -v - 1;
        else
          pi_[p] = i, pj_[p] = v, ++p;
    }
  }
}

bool NeighbourList::needs_rebuild(const ParticleState& s) const {
  const std::size_t n = s.size();
  if (x_ref_.size() != n) return true;
  if (n < 2) return false;
  const V3 mean = (1.0 / static_cast<double>(n)) * displacement_sum(s, 0, n);
  return moved_beyond(s, mean, 0, n);
}

V3 NeighbourList::displacement_sum(const ParticleState& s, std::size_t lo, std::size_t hi) const {
  V3 sum{};
  for (std::size_t i = lo; i < hi; ++i) sum += s.x[i] - x_ref_[i];
  return sum;
}

bool NeighbourList::moved_beyond(const ParticleState& s, V3 mean, std::size_t lo,
                                 std::size_t hi) const {
  const double lim2 = 0.25 * skin_ * skin_;
  for (std::size_t i = lo; i < hi; ++i)
    if (norm2(s.x[i] - x_ref_[i] - mean) > lim2) return true;
  return false;
}

}  // namespace fragkit::sim
