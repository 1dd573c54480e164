// Periodic-box packer: random gas, staged compression, FIRE relaxation of overlaps.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "fragkit/error.hpp"
#include "fragkit/sim/packer.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace fragkit::sim {

namespace {

// Uniform [0, 1) from the top 53 bits: the same stream on every standard library.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Full (both directions) Verlet list in compressed rows, built through a periodic cell list.
// Each entry carries the periodic image of j seen from i as a code into the 27 shifts
// (valid until the next build); one byte instead of three doubles keeps the list small.
struct NeighbourList {
  std::vector<std::int32_t> start, index;
  std::vector<std::uint8_t> image;
  std::array<Vec3, 27> shift;
  std::vector<Vec3> built_at;
};

double wrap(double x, double L) {
  x = std::fmod(x, L);
  return x < 0 ? x + L : x;
}

void build_list(std::vector<Vec3>& x, const std::vector<double>& r, double L, double skin,
                double r_max, NeighbourList& nl) {
  const std::size_t n = x.size();
  for (auto& p : x)
    for (double& c : p) c = wrap(c, L);
  const double cell_min = 2 * r_max + skin;
  const int nc = std::max(1, static_cast<int>(std::floor(L / cell_min)));
  const double h = L / nc;
  auto cell_of = [&](const Vec3& p) {
    int c[3];
    for (int k = 0; k < 3; ++k) c[k] = std::min(nc - 1, static_cast<int>(p[k] / h));
    return (c[2] * nc + c[1]) * nc + c[0];
  };
  const std::size_t ncell = static_cast<std::size_t>(nc) * nc * nc;
  std::vector<std::int32_t> head(ncell + 1, 0), order(n);
  std::vector<int> cell(n);
  for (std::size_t i = 0; i < n; ++i) ++head[(cell[i] = cell_of(x[i])) + 1];
  for (std::size_t c = 0; c < ncell; ++c) head[c + 1] += head[c];
  {
    std::vector<std::int32_t> fill(head.begin(), head.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[cell[i]]++] = static_cast<std::int32_t>(i);
  }
  nl.start.assign(n + 1, 0);
  nl.index.clear();
  nl.image.clear();
  nl.index.reserve(n * 16);
  nl.image.reserve(n * 16);
  for (int c = 0; c < 27; ++c)
    nl.shift[c] = {L * (c % 3 - 1), L * (c / 3 % 3 - 1), L * (c / 9 - 1)};
  std::vector<int> near;
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cell[i];
    const int cx = c % nc, cy = (c / nc) % nc, cz = c / (nc * nc);
    near.clear();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          near.push_back((((cz + dz + nc) % nc) * nc + (cy + dy + nc) % nc) * nc +
                         (cx + dx + nc) % nc);
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());  // small boxes: nc < 3
    for (int cc : near)
      for (std::int32_t a = head[cc]; a < head[cc + 1]; ++a) {
        const std::int32_t j = order[a];
        if (j == static_cast<std::int32_t>(i)) continue;
        double d2 = 0;
        int code = 0, weight = 1;
        for (int k = 0; k < 3; ++k) {
          double d = x[j][k] - x[i][k];
          const double m = -std::nearbyint(d / L);  // -1, 0 or 1 (coordinates are wrapped)
          d += m * L;
          d2 += d * d;
          code += (static_cast<int>(m) + 1) * weight;
          weight *= 3;
        }
        const double cut = r[i] + r[j] + skin;
        if (d2 < cut * cut) {
          nl.index.push_back(j);
          nl.image.push_back(static_cast<std::uint8_t>(code));
        }
      }
    nl.start[i + 1] = static_cast<std::int32_t>(nl.index.size());
  }
  nl.built_at = x;
}

// Harmonic overlap forces F_i = sum_j (r_i + r_j - d_ij) n_ji (k = 1); returns nothing,
// fills f and the per-particle maximum relative overlap.
void overlap_forces(const std::vector<Vec3>& x, const std::vector<double>& r,
                    const NeighbourList& nl, std::vector<Vec3>& f, std::vector<double>& max_rel,
                    bool parallel) {
  const auto n = static_cast<std::int64_t>(x.size());
#pragma omp parallel for schedule(static) if (parallel)
  for (std::int64_t i = 0; i < n; ++i) {
    Vec3 fi{0, 0, 0};
    double worst = 0;
    for (std::int32_t a = nl.start[i]; a < nl.start[i + 1]; ++a) {
      const std::int32_t j = nl.index[a];
      const Vec3& sh = nl.shift[nl.image[a]];
      double d[3], d2 = 0;
      for (int k = 0; k < 3; ++k) {
        d[k] = x[i][k] - x[j][k] - sh[k];
        d2 += d[k] * d[k];
      }
      const double s = r[i] + r[j];
      if (d2 >= s * s) continue;
      const double dist = std::sqrt(d2);
      const double ov = s - dist;
      worst = std::max(worst, ov / s);
      if (dist > 0)
        for (int k = 0; k < 3; ++k) fi[k] += ov * d[k] / dist;
      else
        fi[0] += ov * (i < j ? -1 : 1);  // coincident centres: push apart along x
    }
    f[i] = fi;
    max_rel[i] = worst;
  }
}

// FIRE relaxation at fixed box. Returns true when every overlap is below tol.
bool relax(std::vector<Vec3>& x, const std::vector<double>& r, double L, double r_max, double tol,
           int max_iter, bool parallel, std::int64_t& iterations) {
  const std::size_t n = x.size();
  const double skin = 0.3;
  NeighbourList nl;
  build_list(x, r, L, skin, r_max, nl);
  std::vector<Vec3> v(n, Vec3{0, 0, 0}), f(n);
  std::vector<double> worst(n);
  // FIRE constants (Bitzek et al. 2006); time unit sqrt(m/k) with m = k = 1. dt_max = 0.4 is
  // below 2/omega_max for ~7 contacts and cut the iterations by a third against 0.2.
  const double dt_max = 0.4, f_inc = 1.1, f_dec = 0.5, alpha0 = 0.1, f_alpha = 0.99;
  const int n_min = 5;
  double dt = 0.05, alpha = alpha0;
  int n_pos = 0;
  for (int it = 0; it < max_iter; ++it) {
    overlap_forces(x, r, nl, f, worst, parallel);
    ++iterations;
    if (*std::max_element(worst.begin(), worst.end()) < tol) return true;
    double p = 0, fn = 0, vn = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        p += f[i][k] * v[i][k];
        fn += f[i][k] * f[i][k];
        vn += v[i][k] * v[i][k];
      }
    if (p > 0) {
      const double mix = fn > 0 ? alpha * std::sqrt(vn / fn) : 0.0;
      for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) v[i][k] = (1 - alpha) * v[i][k] + mix * f[i][k];
      if (++n_pos > n_min) {
        dt = std::min(dt * f_inc, dt_max);
        alpha *= f_alpha;
      }
    } else {
      for (auto& vi : v) vi = {0, 0, 0};
      dt *= f_dec;
      alpha = alpha0;
      n_pos = 0;
    }
    double moved2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double m2 = 0;
      for (int k = 0; k < 3; ++k) {
        v[i][k] += dt * f[i][k];
        x[i][k] += dt * v[i][k];
        const double d = x[i][k] - nl.built_at[i][k];
        m2 += d * d;
      }
      moved2 = std::max(moved2, m2);
    }
    if (4 * moved2 > skin * skin) build_list(x, r, L, skin, r_max, nl);
  }
  return false;
}

}  // namespace

void sort_spatially(std::vector<Vec3>& x, std::vector<double>& r, double L) {
  // Cells of about two diameters, visited z-major; neighbours end up close in memory.
  const int nc = std::max(1, static_cast<int>(L / 2.0));
  const double h = L / nc;
  std::vector<std::pair<std::int64_t, std::int32_t>> key(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::int64_t c[3];
    for (int k = 0; k < 3; ++k)
      c[k] =
          std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(x[i][k] / h)), 0, nc - 1);
    key[i] = {(c[2] * nc + c[1]) * nc + c[0], static_cast<std::int32_t>(i)};
  }
  std::sort(key.begin(), key.end());
  std::vector<Vec3> xs(x.size());
  std::vector<double> rs(r.size());
  for (std::size_t a = 0; a < key.size(); ++a) {
    xs[a] = x[key[a].second];
    rs[a] = r[key[a].second];
  }
  x = std::move(xs);
  r = std::move(rs);
}

BoxPacking pack_periodic_box(std::size_t n, double size_spread, std::uint64_t seed,
                             const BoxPackerOptions& o) {
  if (n < 1) throw Error::parameter("BoxPacker", "n", std::to_string(n), "n >= 1");
  if (!(size_spread >= 0 && size_spread < 0.5))
    throw Error::parameter("BoxPacker", "size_spread", fmt::format("{}", size_spread),
                           "0 <= size_spread < 0.5");
#ifdef _OPENMP
  const int saved_threads = omp_get_max_threads();
  if (o.threads > 0) omp_set_num_threads(o.threads);
#endif
  const bool parallel = n > o.parallel_threshold;
  std::mt19937_64 rng(seed);
  BoxPacking out;
  out.radius.resize(n);
  double volume = 0;
  for (auto& r : out.radius) {
    r = 0.5 * (1 + size_spread * (2 * uniform01(rng) - 1));
    volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  const double r_max = 0.5 * (1 + size_spread);
  auto side = [&](double phi) { return std::cbrt(volume / phi); };
  double phi = o.start_fraction;
  double L = side(phi);
  out.position.resize(n);
  for (auto& p : out.position)
    for (double& c : p) c = L * uniform01(rng);
  sort_spatially(out.position, out.radius, L);

  // Relax the gas, then compress in stages; a stage that fails halves the step.
  if (!relax(out.position, out.radius, L, r_max, o.overlap_tolerance, o.initial_iterations,
             parallel, out.iterations))
    throw Error::numerical("BoxPacker",
                           fmt::format("the initial gas at solid fraction {} did not relax", phi));
  std::vector<Vec3> good = out.position;
  double good_phi = phi, step = o.fraction_step;
  while (step > 0 && step >= o.min_fraction_step) {
    const double trial = good_phi + step;
    const double L_new = side(trial), scale = L_new / side(good_phi);
    std::vector<Vec3> x = good;
    for (auto& p : x)
      for (double& c : p) c *= scale;
    if (relax(x, out.radius, L_new, r_max, o.overlap_tolerance, o.stage_iterations, parallel,
              out.iterations)) {
      good = std::move(x);
      good_phi = trial;
      ++out.stages;
    } else {
      step *= 0.5;
    }
  }
  L = side(good_phi);
  // Remove what overlap is left: scale all radii by the worst contact ratio.
  double worst = 1.0;
  {
    NeighbourList nl;
    build_list(good, out.radius, L, 0.0, r_max, nl);
    for (std::size_t i = 0; i < n; ++i)
      for (std::int32_t a = nl.start[i]; a < nl.start[i + 1]; ++a) {
        const std::int32_t j = nl.index[a];
        double d2 = 0;
        for (int k = 0; k < 3; ++k) {
          double d = good[i][k] - good[j][k];
          d -= L * std::nearbyint(d / L);
          d2 += d * d;
        }
        worst = std::min(worst, std::sqrt(d2) / (out.radius[i] + out.radius[j]));
      }
  }
  for (auto& r : out.radius) r *= worst;
  out.position = std::move(good);
  out.box_side = L;
  out.solid_fraction = good_phi * worst * worst * worst;
#ifdef _OPENMP
  omp_set_num_threads(saved_threads);
#endif
  return out;
}

BoxPacking pack_periodic_box_densest(std::size_t n, double size_spread, std::uint64_t seed,
                                     const BoxPackerOptions& o, double floor_fraction,
                                     const std::string& key, double* used) {
  const double floor = std::min(floor_fraction, o.start_fraction);
  BoxPackerOptions trial = o;
  for (int k = 0;; ++k) {
    trial.start_fraction = o.start_fraction - 0.0025 * k;  // no accumulated rounding
    try {
      BoxPacking b = pack_periodic_box(n, size_spread, seed, trial);
      if (used) *used = trial.start_fraction;
      return b;
    } catch (const Error& e) {
      if (e.kind() != Error::Kind::numerical) throw;
      if (trial.start_fraction - 0.0025 < floor - 1e-12)
        throw Error::parameter(
            "Scene", key, fmt::format("{}", o.start_fraction),
            fmt::format("a gas that relaxes; none did down to {:.6g} ({} spheres, "
                        "seed {})",
                        trial.start_fraction, n, seed));
    }
  }
}

}  // namespace fragkit::sim
