#include "fragkit/sim/packing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fragkit/error.hpp"

namespace fragkit::sim {

Vec3 Packing::centroid() const {
  Vec3 c{0, 0, 0};
  if (position.empty()) return c;
  for (const auto& p : position)
    for (int k = 0; k < 3; ++k) c[k] += p[k];
  for (int k = 0; k < 3; ++k) c[k] /= static_cast<double>(position.size());
  return c;
}

double Packing::bounding_radius() const {
  const Vec3 c = centroid();
  double r_max = 0;
  for (std::size_t i = 0; i < position.size(); ++i) {
    const double dx = position[i][0] - c[0], dy = position[i][1] - c[1], dz = position[i][2] - c[2];
    r_max = std::max(r_max, std::sqrt(dx * dx + dy * dy + dz * dz) + radius[i]);
  }
  return r_max;
}

double Packing::solid_fraction() const {
  if (position.empty()) return 0.0;
  double v = 0;
  for (double r : radius) v += r * r * r;
  const double rb = bounding_radius();
  return v / (rb * rb * rb);  // (4/3 pi r^3) / (4/3 pi R^3)
}

namespace {
// Volume of the part of a sphere (radius r, centre at distance d) inside a ball of radius R.
double volume_inside(double R, double r, double d) {
  constexpr double k = 4.0 / 3.0 * std::numbers::pi;
  if (d >= R + r) return 0.0;
  if (d + r <= R) return k * r * r * r;
  if (d + R <= r) return k * R * R * R;
  // lens of two intersecting spheres (e.g. Weisstein, MathWorld "Sphere-Sphere Intersection")
  const double h = R + r - d;
  return std::numbers::pi * h * h *
         (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * r * R - 3 * R * R) / (12 * d);
}
}  // namespace

double Packing::solid_fraction_within(double R) const {
  if (!(R > 0)) return 0.0;
  const Vec3 c = centroid();
  double v = 0;
  for (std::size_t i = 0; i < position.size(); ++i) {
    const double dx = position[i][0] - c[0], dy = position[i][1] - c[1], dz = position[i][2] - c[2];
    v += volume_inside(R, radius[i], std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  return v / (4.0 / 3.0 * std::numbers::pi * R * R * R);
}

double Packing::core_solid_fraction() const {
  if (position.empty()) return 0.0;
  double r_mean = 0;
  for (double r : radius) r_mean += r;
  r_mean /= static_cast<double>(radius.size());
  const double core = bounding_radius() - 4 * r_mean;
  return core > 2 * r_mean ? solid_fraction_within(core) : solid_fraction();
}

double Packing::coordination_number() const {
  return position.empty()
             ? 0.0
             : 2.0 * static_cast<double>(bonds.size()) / static_cast<double>(position.size());
}

double Packing::mass(double density) const {
  double v = 0;
  for (double r : radius) v += r * r * r;
  return density * 4.0 / 3.0 * std::numbers::pi * v;
}

void Packing::check(const std::string& where) const {
  if (radius.size() != position.size())
    throw Error::data(where,
                      fmt::format("{} positions but {} radii", position.size(), radius.size()));
  for (std::size_t i = 0; i < position.size(); ++i) {
    if (!(std::isfinite(radius[i]) && radius[i] > 0))
      throw Error::data(
          where,
          fmt::format("particle {}: radius = {} m, expected a finite value > 0", i, radius[i]));
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(position[i][k]))
        throw Error::data(
            where, fmt::format("particle {}: coordinate {} = {}, expected a finite value", i, k,
                               position[i][k]));
  }
  const auto n = static_cast<std::int64_t>(position.size());
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    const auto [i, j] = bonds[b];
    if (i < 0 || j < 0 || i >= n || j >= n || i >= j)
      throw Error::data(where,
                        fmt::format("bond {} = ({}, {}): expected 0 <= i < j < {}", b, i, j, n));
  }
}

}  // namespace fragkit::sim
