// Hand-built samples for the engine tests (no packer): chains, pairs, lattice balls.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"

namespace fragkit::sim::test {

/// A scene whose beams never break (for elastic checks); defaults otherwise.
inline Scene unbreakable_scene() {
  Scene s;
  s.breaking.threshold_strain = 1e3;
  s.breaking.threshold_bending_deg = 1e6;
  s.integration.threads = 1;  // tiny systems: threads only add barrier cost
  return s;
}

/// n particles of radius r along +x at spacing a, starting at (0, 0, z0), bonded in sequence.
inline Packing chain(int n, double a, double r, double z0 = 1.0) {
  Packing p;
  for (int k = 0; k < n; ++k) {
    p.position.push_back({k * a, 0.0, z0});
    p.radius.push_back(r);
    if (k > 0) p.bonds.push_back({k - 1, k});
  }
  return p;
}

/// FCC lattice (nearest-neighbour distance a) inside a ball of diameter D centred at
/// (0, 0, z0), each site jittered by up to jitter*a, radius r; bonds between pairs closer
/// than 1.2 a.
inline Packing lattice_ball(double diameter, double a, double r, double jitter, std::uint64_t seed,
                            double z0 = 1.0) {
  Packing p;
  std::mt19937_64 rng(seed);
  auto u = [&rng] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53 * 2.0 - 1.0; };
  const double c = a * std::sqrt(2.0);  // cubic cell edge
  const int m = static_cast<int>(diameter / c) + 2;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int ix = -m; ix <= m; ++ix)
    for (int iy = -m; iy <= m; ++iy)
      for (int iz = -m; iz <= m; ++iz)
        for (const auto& b : basis) {
          const double x = (ix + b[0]) * c, y = (iy + b[1]) * c, z = (iz + b[2]) * c;
          if (x * x + y * y + z * z > 0.25 * diameter * diameter) continue;
          p.position.push_back(
              {x + jitter * a * u(), y + jitter * a * u(), z0 + z + jitter * a * u()});
          p.radius.push_back(r);
        }
  const int n = static_cast<int>(p.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double dx = p.position[j][0] - p.position[i][0],
                   dy = p.position[j][1] - p.position[i][1],
                   dz = p.position[j][2] - p.position[i][2];
      if (dx * dx + dy * dy + dz * dz < 1.44 * a * a) p.bonds.push_back({i, j});
    }
  return p;
}

}  // namespace fragkit::sim::test
