#include "fragkit/sim/beam.hpp"

#include <cmath>
#include <random>

namespace fragkit::sim {
namespace {

// A unit vector normal to n, deterministic: built from the axis least aligned with n.
V3 any_normal(V3 n) {
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  V3 e = ax <= ay && ax <= az ? V3{1, 0, 0} : (ay <= az ? V3{0, 1, 0} : V3{0, 0, 1});
  V3 u = e - dot(e, n) * n;
  return (1.0 / norm(u)) * u;
}

}  // namespace

void BeamSet::reset_undeformed(const ParticleState& s, const BeamMaterial& mat, std::size_t k) {
  const V3 r = s.x[j[k]] - s.x[i[k]];
  const double l = norm(r);
  const V3 rh = (1.0 / l) * r;
  const V3 u = any_normal(rh);
  material = mat;
  rest_length[k] = l;
  // rest frame (r^, u, r^ x u) in world, then in each body frame: c = conj(q) f
  const Quat f = quat_from_frame(rh, u);
  frame_i[k] = normalized(mul(conj(s.q[i[k]]), f));
  frame_j[k] = normalized(mul(conj(s.q[j[k]]), f));
  intact[k] = 1;
}

void BeamSet::reserve(std::size_t n, bool healing_columns) {
  i.reserve(n);
  j.reserve(n);
  rest_length.reserve(n);
  frame_i.reserve(n);
  frame_j.reserve(n);
  intact.reserve(n);
  if (healing_columns) {
    broken_step.reserve(n);
    pressed_time.reserve(n);
    heal_count.reserve(n);
  }
}

void BeamSet::add(const ParticleState& s, const BeamMaterial& mat, std::int32_t a, std::int32_t b,
                  bool healing_columns) {
  if (a > b) std::swap(a, b);
  i.push_back(a);
  j.push_back(b);
  rest_length.push_back(0.0);
  frame_i.push_back({});
  frame_j.push_back({});
  intact.push_back(1);
  if (healing_columns) {
    broken_step.push_back(-1);
    pressed_time.push_back(0.0);
    heal_count.push_back(0);
  }
  reset_undeformed(s, mat, size() - 1);
}

void draw_weibull_thresholds(BeamSet& beams, double eps_th, double theta_th_rad, double shape,
                             std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  // u in (0, 1) from the top 53 bits, so results do not depend on the standard library
  auto uniform = [&rng] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  const std::size_t n = beams.size();
  beams.threshold_strain.resize(n);
  beams.threshold_bending.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    // Weibull disorder of the thresholds (Carmona et al. 2008, Sec. II)
    beams.threshold_strain[k] = eps_th * std::pow(-std::log(1.0 - uniform()), 1.0 / shape);
    beams.threshold_bending[k] = theta_th_rad * std::pow(-std::log(1.0 - uniform()), 1.0 / shape);
  }
}

}  // namespace fragkit::sim
