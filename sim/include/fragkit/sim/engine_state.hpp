// The complete dynamic state of an Engine as plain data: what Engine::state_snapshot returns and
// Engine::restore takes. Stepping on from a restored state is bit-identical to the engine the
// state was taken from (same scene, same thread count). The file format lives elsewhere
// (io/checkpoint.hpp maps this struct to HDF5); the engine knows none.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/time_step.hpp"
#include "fragkit/sim/vector3.hpp"

namespace fragkit::sim {

/// An engine's dynamic state. Per-particle columns have one entry per particle (n); the beam
/// columns follow BeamSet (the optional ones empty when their feature is off).
struct EngineState {
  std::int64_t step = 0;          ///< steps taken
  double time = 0.0;              ///< simulated time [s]
  double time_step = 0.0;         ///< dt [s]
  StableStep stable_step;         ///< stable bounds the step was chosen from [s]
  double stable_step_seen = 0.0;  ///< Engine::stable_step_seen [s]
  int threads = 1;                ///< force-loop thread count (fixes the summation order)
  double dissipated = 0.0;        ///< cumulative damping + friction work [J]
  double broken_energy = 0.0;     ///< elastic energy of beams at breaking [J]
  std::int64_t broken = 0, broken_stretching = 0, healed = 0;  ///< event counters
  double wall_force = 0.0;     ///< wall normal force, last evaluation [N]
  bool touching_wall = false;  ///< some particle overlapped the wall

  // particles
  std::vector<double> radius;  ///< [m] (must equal the restored engine's)
  std::vector<V3> x;           ///< centre position [m]
  std::vector<V3> v;           ///< velocity [m/s]
  std::vector<Quat> q;         ///< orientation (body -> world) [1]
  std::vector<V3> w;           ///< angular velocity, world frame [rad/s]
  std::vector<V3> f;           ///< force of the last evaluation [N] (Verlet's first half kick)
  std::vector<V3> m;           ///< torque of the last evaluation [N m]
  /// Gear predictor-corrector history: scaled derivatives 2..5 of translation (gear_g[k - 2])
  /// and rotation (gear_h[k - 2]), n entries each; all empty when absent (Verlet, or Gear
  /// before its first step).
  std::array<std::vector<V3>, 4> gear_g, gear_h;

  /// Every beam column; the material is the engine's (not taken from here on restore).
  BeamSet beams;
  /// Per beam (healing only, else empty): broken and not pressed before the next
  /// neighbour-list build, so healing skips it.
  std::vector<std::uint8_t> dormant;

  // the neighbour list as it is, so a restored engine rebuilds when the original does
  std::vector<std::int32_t> pair_first, pair_second;  ///< listed contact pairs (i, j)
  std::vector<V3> reference_positions;  ///< positions at the last build [m], n entries
  std::int64_t neighbour_builds = 0;    ///< builds so far
  V3 list_mean{};  ///< mean displacement since the build at the last list check [m]
  V3 list_step{};  ///< its change over the last step [m] (the next check's prediction)

  /// The force loop's particle ranges (Engine::thread_ranges), threads + 1 entries ascending
  /// from 0 to n; empty: the equal split until the next neighbour-list build rebalances.
  std::vector<std::int32_t> thread_ranges;
};

}  // namespace fragkit::sim
