// Structure-of-arrays particle state of the engine: one entry per particle in every
// column. Spheres: isotropic moment of inertia J = (2/5) m r^2, so angular velocities
// are kept in the world frame. Rotation matrices are not cached: the beams compose q with
// their rest frames (beam.hpp); rotation_matrix(q[i]) gives one when needed.
#pragma once

#include <cstddef>
#include <vector>

#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/vector3.hpp"

namespace fragkit::sim {

/// Positions, velocities, orientations and the loads of the last force evaluation.
struct ParticleState {
  std::vector<V3> x;                ///< centre position [m]
  std::vector<V3> v;                ///< velocity [m/s]
  std::vector<Quat> q;              ///< orientation (body -> world) [1]
  std::vector<V3> w;                ///< angular velocity, world frame [rad/s]
  std::vector<double> radius;       ///< [m]
  std::vector<double> mass;         ///< [kg]
  std::vector<double> inertia;      ///< moment of inertia (2/5) m r^2 [kg m^2]
  std::vector<double> inv_mass;     ///< 1/mass [1/kg]
  std::vector<double> inv_inertia;  ///< 1/inertia [1/(kg m^2)]
  std::vector<V3> f;                ///< total force of the last evaluation [N]
  std::vector<V3> m;                ///< total torque of the last evaluation, world frame [N m]

  std::size_t size() const { return x.size(); }
  /// Reserves room for n particles in every column.
  void reserve(std::size_t n);
  /// Appends a particle at rest with identity orientation.
  void add(V3 position, double radius_m, double density_kg_m3);
  /// Total mass [kg].
  double total_mass() const;
};

/// Particles of a packing with material density [kg/m^3], at rest, identity orientation.
ParticleState make_state(const Packing& packing, double density_kg_m3);

}  // namespace fragkit::sim
