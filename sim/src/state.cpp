#include "fragkit/sim/state.hpp"

#include <numbers>

namespace fragkit::sim {

void ParticleState::add(V3 position, double r, double density) {
  const double mass_kg = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double j = 0.4 * mass_kg * r * r;
  x.push_back(position);
  v.push_back({});
  q.push_back({});
  w.push_back({});
  radius.push_back(r);
  mass.push_back(mass_kg);
  inertia.push_back(j);
  inv_mass.push_back(1.0 / mass_kg);
  inv_inertia.push_back(1.0 / j);
  f.push_back({});
  m.push_back({});
}

void ParticleState::reserve(std::size_t n) {
  x.reserve(n);
  v.reserve(n);
  q.reserve(n);
  w.reserve(n);
  radius.reserve(n);
  mass.reserve(n);
  inertia.reserve(n);
  inv_mass.reserve(n);
  inv_inertia.reserve(n);
  f.reserve(n);
  m.reserve(n);
}

double ParticleState::total_mass() const {
  double s = 0.0;
  for (double mi : mass) s += mi;
  return s;
}

ParticleState make_state(const Packing& packing, double density) {
  ParticleState s;
  const std::size_t n = packing.size();
  s.reserve(
      n);  // every column exactly n: no growth slack (up to 2x) in the engine's largest arrays
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = packing.position[i];
    s.add({p[0], p[1], p[2]}, packing.radius[i], density);
  }
  return s;
}

}  // namespace fragkit::sim
