#include "fragkit/sim/bond_gaps.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fragkit/error.hpp"

namespace fragkit::sim {

namespace {
// Type-7 quantile of sorted values (Hyndman and Fan, Am. Stat. 50, 361, 1996).
double quantile(const std::vector<double>& sorted, double p) {
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}
}  // namespace

BondGapStats bond_gap_stats(const Packing& p) {
  BondGapStats s;
  s.bonds = p.bonds.size();
  s.particles = p.size();
  s.unbonded_edges = p.unbonded_edges;
  std::vector<std::int64_t> count(p.size(), 0);
  std::vector<double> gap;
  gap.reserve(p.bonds.size());
  const auto n = static_cast<std::int64_t>(p.size());
  for (const auto& [i, j] : p.bonds) {
    if (i < 0 || j < 0 || i >= n || j >= n || p.radius.size() != p.size())
      throw Error::data("bond gaps",
                        fmt::format("bond ({}, {}) of a packing of {} particles", i, j, p.size()));
    double d2 = 0;
    for (int k = 0; k < 3; ++k)
      d2 += (p.position[j][k] - p.position[i][k]) * (p.position[j][k] - p.position[i][k]);
    gap.push_back(std::sqrt(d2) / (p.radius[i] + p.radius[j]) - 1);
    ++count[i];
    ++count[j];
  }
  s.beams_per_particle = p.coordination_number();
  if (!count.empty()) {
    const auto [lo, hi] = std::minmax_element(count.begin(), count.end());
    s.beams_per_particle_min = *lo;
    s.beams_per_particle_max = *hi;
    s.particles_without_beam = static_cast<std::size_t>(std::count(count.begin(), count.end(), 0));
  }
  if (gap.empty()) return s;
  std::sort(gap.begin(), gap.end());
  s.min = gap.front();
  s.q05 = quantile(gap, 0.05);
  s.q25 = quantile(gap, 0.25);
  s.median = quantile(gap, 0.50);
  s.q75 = quantile(gap, 0.75);
  s.q95 = quantile(gap, 0.95);
  s.max = gap.back();
  return s;
}

std::string bond_gap_report(const BondGapStats& s, std::size_t w) {
  std::string out = fmt::format(
      "{:<{}}l0/(r_i + r_j) - 1 of {} beams: min {:.4g}, 5% {:.4g}, 25% {:.4g}, median {:.4g}, "
      "75% {:.4g}, 95% {:.4g}, max {:.4g}\n",
      "bond gaps", w, s.bonds, s.min, s.q05, s.q25, s.median, s.q75, s.q95, s.max);
  out += fmt::format("{:<{}}{:.4f} beams per particle (min {}, max {}); {} without a beam\n",
                     "beam count", w, s.beams_per_particle, s.beams_per_particle_min,
                     s.beams_per_particle_max, s.particles_without_beam);
  out += s.unbonded_edges >= 0
             ? fmt::format("{:<{}}{} Delaunay edges between the sample's particles\n", "unbonded",
                           w, s.unbonded_edges)
             : fmt::format("{:<{}}unknown (not recorded: bonds from a file, or an older file)\n",
                           "unbonded", w);
  return out;
}

}  // namespace fragkit::sim
