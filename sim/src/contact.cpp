#include "fragkit/sim/contact.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "fragkit/error.hpp"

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
  double rmax;
};

CellGrid cell_grid(const V3* x, const double* radius, std::size_t n, double skin) {
  double rmax = 0.0;
  V3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
        std::numeric_limits<double>::max()};
  V3 hi{-lo.x, -lo.y, -lo.z};
  for (std::size_t i = 0; i < n; ++i) {
    rmax = std::max(rmax, radius[i]);
    lo = {std::min(lo.x, x[i].x), std::min(lo.y, x[i].y), std::min(lo.z, x[i].z)};
    hi = {std::max(hi.x, x[i].x), std::max(hi.y, x[i].y), std::max(hi.z, x[i].z)};
  }
  // Cell edge = the largest search distance, however far fragments spread: only occupied
  // cells are stored. Grown only if the cell keys would not fit 62 bits.
  double h = 2.0 * rmax + skin;
  const V3 ext = hi - lo;
  auto cells_for = [&](double hh) {
    return (std::floor(ext.x / hh) + 1) * (std::floor(ext.y / hh) + 1) *
           (std::floor(ext.z / hh) + 1);
  };
  while (cells_for(h) > 0x1.0p62) h *= 2.0;
  const std::int64_t nx = static_cast<std::int64_t>(std::floor(ext.x / h)) + 1;
  const std::int64_t ny = static_cast<std::int64_t>(std::floor(ext.y / h)) + 1;
  const std::int64_t nz = static_cast<std::int64_t>(std::floor(ext.z / h)) + 1;
  return {lo, h, nx, ny, nz, rmax};
}

// Stable LSD radix sort of idx by key (11-bit digits, up to the highest set bit): equal keys
// keep their order. tmp_key, tmp_idx: scratch of the same size.
void radix_sort(std::vector<std::int64_t>& key, std::vector<std::int32_t>& idx,
                std::vector<std::int64_t>& tmp_key, std::vector<std::int32_t>& tmp_idx) {
  const std::size_t n = key.size();
  std::int64_t max_key = 0;
  for (const std::int64_t k : key) max_key = std::max(max_key, k);
  tmp_key.resize(n);
  tmp_idx.resize(n);
  constexpr int kBits = 11;
  constexpr std::size_t kBins = std::size_t{1} << kBits;
  std::vector<std::size_t> count(kBins);
  for (int shift = 0; shift < 63 && (max_key >> shift) > 0; shift += kBits) {
    std::fill(count.begin(), count.end(), 0);
    for (const std::int64_t k : key) ++count[static_cast<std::size_t>(k >> shift) & (kBins - 1)];
    std::size_t sum = 0;
    for (auto& c : count) sum += std::exchange(c, sum);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t d = count[static_cast<std::size_t>(key[i] >> shift) & (kBins - 1)]++;
      tmp_key[d] = key[i];
      tmp_idx[d] = idx[i];
    }
    key.swap(tmp_key);
    idx.swap(tmp_idx);
  }
}

}  // namespace

void NeighbourList::build_cells(const double* radius) {
  const std::size_t n = x_ref_.size();
  const V3* x = x_ref_.data();
  const CellGrid g = cell_grid(x, radius, n, skin_);
  grid_h_ = g.h;
  grid_n_[0] = g.nx, grid_n_[1] = g.ny, grid_n_[2] = g.nz;
  rmax_ = g.rmax;
  const V3 lo = g.lo;
  const double h = g.h;
  const std::int64_t nx = g.nx, ny = g.ny, nz = g.nz;
  auto coord = [&](double v, double l, std::int64_t nmax) {
    return std::min<std::int64_t>(static_cast<std::int64_t>((v - l) / h), nmax - 1);
  };
  // the particles sorted by cell key (z, y, x), in index order within a cell
  key_.resize(n);
  sorted_.resize(n);
  margin_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t c[3] = {coord(x[i].x, lo.x, nx), coord(x[i].y, lo.y, ny),
                               coord(x[i].z, lo.z, nz)};
    key_[i] = (c[2] * ny + c[1]) * nx + c[0];
    sorted_[i] = static_cast<std::int32_t>(i);
    // until the search sets the margin: the distance from x_i to the nearest face of its
    // cell [m] (margin_for)
    const double v[3] = {x[i].x - lo.x, x[i].y - lo.y, x[i].z - lo.z};
    double inset = h;
    for (int a = 0; a < 3; ++a) {
      const double low = v[a] - static_cast<double>(c[a]) * h;
      inset = std::min({inset, low, h - low});
    }
    margin_[i] = std::max(inset, 0.0);
  }
  radix_sort(key_, sorted_, key_tmp_, sorted_tmp_);
  // the occupied cells: key, first sorted particle; each particle's cell
  cell_key_.clear();
  cell_start_.clear();
  cell_of_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (k == 0 || key_[k] != key_[k - 1]) {
      cell_key_.push_back(key_[k]);
      cell_start_.push_back(static_cast<std::int32_t>(k));
    }
    cell_of_[sorted_[k]] = static_cast<std::int32_t>(cell_key_.size() - 1);
  }
  const std::size_t ncell = cell_key_.size();
  cell_start_.push_back(static_cast<std::int32_t>(n));
  // per occupied cell and row (dz, dy): the sorted particles of the cells x-1 .. x+1 of that
  // row, [rows_[2r], rows_[2r + 1]). The targets grow with the cell key, so one forward
  // sweep per row finds them all.
  rows_.resize(ncell * 18);
  std::size_t p[9] = {}, q[9] = {};  // the sweeps' positions in cell_key_, one per row
  for (std::size_t c = 0; c < ncell; ++c) {
    const std::int64_t key = cell_key_[c];
    const std::int64_t cx = key % nx, cy = (key / nx) % ny, cz = key / (nx * ny);
    for (int r = 0; r < 9; ++r) {
      const std::int64_t dz = r / 3 - 1, dy = r % 3 - 1;
      std::int32_t* row = &rows_[18 * c + 2 * r];
      if (cz + dz < 0 || cz + dz >= nz || cy + dy < 0 || cy + dy >= ny) {
        row[0] = row[1] = 0;
        continue;
      }
      const std::int64_t mid = key + (dz * ny + dy) * nx;
      const std::int64_t first = mid - (cx > 0), last = mid + (cx + 1 < nx);
      while (p[r] < ncell && cell_key_[p[r]] < first) ++p[r];
      q[r] = std::max(q[r], p[r]);
      while (q[r] < ncell && cell_key_[q[r]] <= last) ++q[r];
      row[0] = cell_start_[p[r]];
      row[1] = cell_start_[q[r]];
    }
  }
}

void NeighbourList::build(const ParticleState& s, int threads) {
  ++builds_;
  x_ref_.assign(s.x.begin(), s.x.end());
  build_lists(s.radius.data(), threads);
}

void NeighbourList::restore(const std::vector<std::int32_t>& first,
                            const std::vector<std::int32_t>& second, std::vector<V3> x_ref,
                            std::int64_t builds, const std::vector<double>& radius) {
  if (x_ref.size() != radius.size())
    throw Error::data("NeighbourList::restore", "the saved list has " +
                                                    std::to_string(x_ref.size()) +
                                                    " reference positions for " +
                                                    std::to_string(radius.size()) + " particles");
  x_ref_ = std::move(x_ref);
  builds_ = builds;
  build_lists(radius.data(), 1);  // the pairs and margins of the saved build
  if (pi_ != first || pj_ != second)
    throw Error::data("NeighbourList::restore",
                      "the saved pairs are not those of the saved reference positions (" +
                          std::to_string(first.size()) + " saved, " + std::to_string(pi_.size()) +
                          " found with skin " + std::to_string(skin_) +
                          " m): a checkpoint of another scene or version");
}

std::size_t NeighbourList::seek_cell(std::size_t from, std::int64_t key) const {
  // the first occupied cell with a key >= key, galloping from `from` (near targets cost
  // a few steps, far ones a binary search)
  const std::vector<std::int64_t>& ck = cell_key_;
  const std::size_t n = ck.size();
  auto first_at_least = [&](std::size_t lo, std::size_t hi) {
    return static_cast<std::size_t>(std::lower_bound(ck.begin() + lo, ck.begin() + hi, key) -
                                    ck.begin());
  };
  std::size_t step = 1;
  if (from < n && ck[from] < key) {  // forward: ck[lo] < key
    for (std::size_t lo = from;; step *= 2) {
      const std::size_t hi = lo + step;
      if (hi >= n || ck[hi] >= key) return first_at_least(lo + 1, std::min(hi, n));
      lo = hi;
    }
  }
  for (std::size_t hi = from;; step *= 2) {  // backward: ck[hi] >= key or hi == n
    if (hi == 0) return 0;
    const std::size_t lo = hi > step ? hi - step : 0;
    if (ck[lo] < key) return first_at_least(lo + 1, hi);
    hi = lo;
  }
}

double NeighbourList::outer_ring_d2(std::size_t i) const {
  // the cells of the 5 x 5 x 5 block around i's cell that are not in its 3 x 3 x 3 block,
  // in ascending key order: the nearest particle in them, squared [m^2]
  const std::int64_t nx = grid_n_[0], ny = grid_n_[1], nz = grid_n_[2];
  std::size_t at = static_cast<std::size_t>(cell_of_[i]);
  const std::int64_t key = cell_key_[at];
  const std::int64_t cx = key % nx, cy = (key / nx) % ny, cz = key / (nx * ny);
  const V3 xi = x_ref_[i];
  double d2 = std::numeric_limits<double>::infinity();
  auto scan = [&](std::int64_t row, std::int64_t x0, std::int64_t x1) {
    x0 = std::max<std::int64_t>(x0, 0), x1 = std::min<std::int64_t>(x1, nx - 1);
    if (x0 > x1) return;
    for (at = seek_cell(at, row * nx + x0); at < cell_key_.size() && cell_key_[at] <= row * nx + x1;
         ++at)
      for (std::int32_t k = cell_start_[at]; k < cell_start_[at + 1]; ++k)
        d2 = std::min(d2, norm2(x_ref_[sorted_[k]] - xi));
  };
  for (std::int64_t dz = -2; dz <= 2; ++dz)
    for (std::int64_t dy = -2; dy <= 2; ++dy) {
      if (cz + dz < 0 || cz + dz >= nz || cy + dy < 0 || cy + dy >= ny) continue;
      const std::int64_t row = (cz + dz) * ny + cy + dy;
      if (std::abs(dz) <= 1 && std::abs(dy) <= 1) {  // the inner rows: their two ends only
        scan(row, cx - 2, cx - 2);
        scan(row, cx + 2, cx + 2);
      } else {
        scan(row, cx - 2, cx + 2);
      }
    }
  return d2;
}

double NeighbourList::margin_for(std::size_t i, double unlisted_d2, double radius_i) const {
  // lower bound G of the distance from i to every particle not listed with it: the nearest
  // one in the 3 x 3 x 3 cells or that block's faces (at least h + inset from x_i); for a
  // lone particle (no unlisted one in those cells) the same one level out, 5 x 5 x 5 cells
  const double inset = margin_[i];  // build_cells: x_i to the nearest face of its cell [m]
  double g = std::min(std::sqrt(unlisted_d2), grid_h_ + inset);
  if (unlisted_d2 == std::numeric_limits<double>::infinity())
    g = std::min(std::sqrt(outer_ring_d2(i)), 2.0 * grid_h_ + inset);
  // gap to any unlisted j >= G - r_i - r_max; the margins m_i + m_j stay below every gap
  const double half_gap = 0.5 * (g - radius_i - rmax_) * (1.0 - 1e-9);
  return std::max(0.5 * skin_, half_gap);
}

void NeighbourList::build_lists(const double* radius, int threads) {
  const std::size_t n = x_ref_.size();
  const V3* x = x_ref_.data();
  pi_.clear();
  pj_.clear();
  if (pi_.capacity() == 0) {  // first build: room for ~8 pairs a particle, grown on demand
    pi_.reserve(8 * n);
    pj_.reserve(8 * n);
  }
  margin_.assign(n, 0.5 * skin_);  // n < 2; else build_cells and the search set them
  touching_.assign(n, 0);
  if (n < 2) return;
  build_cells(radius);
  // pairs of the particles [first, last) in ascending order of i, handed to emit(i, j), and
  // the margins of those particles (the nearest unlisted particle, either index order)
  auto search = [&](std::size_t first, std::size_t last, auto&& emit) {
    for (std::size_t i = first; i < last; ++i) {
      const std::int32_t* row = &rows_[18 * static_cast<std::size_t>(cell_of_[i])];
      const V3 xi = x[i];
      const double ri = radius[i];
      double unlisted = std::numeric_limits<double>::infinity();
      std::int32_t touch = 0;
      for (int r = 0; r < 9; ++r)
        for (std::int32_t k = row[2 * r]; k < row[2 * r + 1]; ++k) {
          const std::int32_t j = sorted_[k];
          if (j == static_cast<std::int32_t>(i)) continue;
          const double cut = ri + radius[j] + skin_;  // symmetric in i, j
          const double d2 = norm2(x[j] - xi);
          if (d2 >= cut * cut) {
            unlisted = std::min(unlisted, d2);
          } else if (j > static_cast<std::int32_t>(i)) {
            emit(static_cast<std::int32_t>(i), j);
            touch += d2 < (ri + radius[j]) * (ri + radius[j]);
          }
        }
      margin_[i] = margin_for(i, unlisted, ri);
      touching_[i] = touch;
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
  V3 sum{};
  for (std::size_t i = 0; i < n; ++i) sum += s.x[i] - x_ref_[i];
  const V3 mean = (1.0 / static_cast<double>(n)) * sum;
  for (std::size_t i = 0; i < n; ++i)
    if (beyond_margin(s.x[i] - x_ref_[i] - mean, margin_[i])) return true;
  return false;
}

}  // namespace fragkit::sim
