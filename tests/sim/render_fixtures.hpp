// Final states for the picture tests: equal spheres at rest at given positions.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "fragkit/sim/simulation.hpp"

namespace fragkit::sim::test {

// Particles at the given positions [m], radius r [m], fragment ids, mass 1e-6 kg each, at
// rest and unrotated.
inline FinalState spheres(const std::vector<std::array<double, 3>>& x, double r,
                          const std::vector<std::int64_t>& frag) {
  FinalState s;
  for (const auto& p : x) {
    s.x.push_back(p[0]);
    s.y.push_back(p[1]);
    s.z.push_back(p[2]);
    s.vx.push_back(0), s.vy.push_back(0), s.vz.push_back(0);
    s.qw.push_back(1), s.qx.push_back(0), s.qy.push_back(0), s.qz.push_back(0);
    s.wx.push_back(0), s.wy.push_back(0), s.wz.push_back(0);
    s.radius.push_back(r);
    s.mass.push_back(1e-6);
  }
  s.fragment = frag;
  return s;
}

}  // namespace fragkit::sim::test
