// The DEM engine: particle state, beams, contacts and the integrators, advanced one step
// at a time. run_impact (simulation.hpp) drives it; tests use it directly on hand-built
// chains and pairs. One step = (predict/drift) -> neighbour-list check -> healing ->
// forces (with breaking) -> (correct/kick). Healing visits the broken beams in beam order
// and skips those found too far apart at the last list build to be pressed before the
// next. Contact pairs pass a touching pre-filter first. Forces use OpenMP with an owner-computes
// split: thread t owns the contiguous particle range [n t/T, n (t+1)/T) and writes only its
// particles' loads; a beam or contact pair with ends in two ranges is evaluated by both owners,
// each adding its own end. No atomics, no per-thread force buffers, results deterministic for a
// fixed thread count (and with 1 thread in plain beam, pair order). Beams and contact pairs are
// evaluated four at a time, one per SIMD lane (beam_block.hpp, contact_block.hpp), their
// loads added in list order; a beam or pair gets the same bits in any block and lane. Particles
// that are near in space should be near in index (the packers sort them), so few beams cross
// ranges. The step loop allocates nothing (except when healing creates beams for never-bonded
// pairs, healing.any_touching_pair, or the neighbour list outgrows its capacity). On a machine
// shared with other jobs run with OMP_WAIT_POLICY=passive: spinning threads at the
// barriers of a step cost 3x (measured at N = 24 000, 2 threads, load 10).
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/contact.hpp"
#include "fragkit/sim/engine_state.hpp"
#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/state.hpp"
#include "fragkit/sim/time_step.hpp"

namespace fragkit::sim {

/// Mechanical energies at one instant [J].
struct Energies {
  double kinetic_translational = 0.0;  ///< sum m v^2/2
  double kinetic_rotational = 0.0;     ///< sum J w^2/2
  double beam_elastic = 0.0;           ///< intact beams
  double contact_elastic = 0.0;        ///< Hertz, particle pairs and wall
  double total() const {
    return kinetic_translational + kinetic_rotational + beam_elastic + contact_elastic;
  }
};

/// A beam that broke in the last step.
struct BreakRecord {
  std::int32_t beam = 0;
  BreakMode mode = BreakMode::none;
  double energy = 0.0;  ///< its elastic energy when it broke [J]
};

class Engine {
 public:
  /// Particles of the packing where they are (at rest), beams along its bonds, undeformed.
  /// Their density is particle_density(scene.sample, packing) (sample_density.hpp): with
  /// sample.density_kind = bulk the packing is taken to be the scene's sphere.
  /// dt: scene.integration.time_step if set (refused with fragkit::Error (parameter) naming
  /// the stable bound when above it and check_time_step), else safety x bound. The bound is
  /// stable_time_step() for velocity Verlet and half of it for Gear (smaller stability region).
  Engine(const Scene& scene, const Packing& packing, bool check_time_step = true);

  /// Advances one step of time_step(). Throws fragkit::Error (numerical) naming the step,
  /// particle and quantity when a position, velocity or angular velocity becomes non-finite.
  void step();

  /// Current energies (one parallel pass; deterministic).
  Energies energies() const;

  /// After changing the state from outside (positions, velocities, orientations): refresh
  /// the neighbour list and forces, and restart the integrator history.
  void refresh();
  /// Sets dt [s] without the stability checks, at set-up and during the run (tests of the
  /// blow-up guard).
  void set_time_step(double dt);

  const ParticleState& state() const { return s_; }
  ParticleState& mutable_state() { return s_; }  ///< call refresh() after changing it
  const BeamSet& beams() const { return b_; }
  const BeamMaterial& material() const { return mat_; }
  const ContactLaw& contact_law() const { return law_; }
  const Scene& scene() const { return scene_; }

  double time_step() const { return dt_; }  ///< [s]
  const StableStep& stable_step() const { return bound_; }
  /// The smallest stable bound for the state as it was at refresh() and at every 8th
  /// neighbour-list build so far (stable_time_step_now: contacts at their overlaps, beams at
  /// their rest lengths) [s]. A check at which dt exceeds it stops the run with
  /// fragkit::Error (numerical).
  double stable_step_seen() const { return bound_seen_; }
  std::int64_t step_count() const { return step_; }
  double time() const { return time_; }  ///< simulated time [s]
  int threads() const { return threads_; }
  /// The force loop's particle ranges: thread t owns [r[t], r[t+1]); rebalanced at every
  /// neighbour-list build to equal work (intact beams and listed pairs of first end i, those
  /// touching at the build counted more).
  const std::vector<std::int32_t>& thread_ranges() const { return part_; }

  double dissipated() const { return dissipated_; }  ///< cumulative damping + friction work [J]
  double broken_energy() const {
    return broken_energy_;
  }  ///< elastic energy of beams at breaking [J]
  std::int64_t broken() const { return broken_; }
  std::int64_t broken_stretching() const { return broken_stretching_; }
  std::int64_t healed() const { return healed_; }
  double wall_force() const { return wall_force_; }      ///< wall normal force, last evaluation [N]
  bool touching_wall() const { return touching_wall_; }  ///< some particle overlaps the wall
  std::size_t contact_pairs() const { return nl_.size(); }
  /// Heap memory held by the state, beams, neighbour list and force buffers [bytes].
  std::size_t memory_bytes() const;
  std::int64_t neighbour_builds() const { return nl_.builds(); }

  /// Breaks (by beam index) and heals (beam indices) of the last step.
  const std::vector<BreakRecord>& last_breaks() const { return last_breaks_; }
  const std::vector<std::int32_t>& last_heals() const { return last_heals_; }

  /// Evaluates all loads into state().f and state().m and breaks beams that fail; a beam
  /// that breaks still contributes its loads of this instant (the step removes them after
  /// the velocity update, so the break happens exactly at this time).
  void compute_forces();

  /// The complete dynamic state (engine_state.hpp): step, time, dt, particles, Gear history,
  /// every beam column, dormant healing candidates, neighbour list, energy and break counters,
  /// thread count and ranges. io/checkpoint.hpp writes it to a file.
  EngineState state_snapshot() const;
  /// Restores a state_snapshot onto an engine of the same scene and radii; stepping on is then
  /// bit-identical to the engine it was taken from. Throws fragkit::Error (data) naming the
  /// EngineState field when a column has the wrong length or an index is out of range.
  void restore(const EngineState& state);
  /// Whether the beams carry per-beam thresholds (breaking.weibull_shape > 0) and the
  /// healing columns (healing.healing_time set): the optional BeamSet columns in use.
  bool beam_disorder() const { return disorder_; }
  bool beam_healing() const { return healing_; }

 private:
  static constexpr int kPad = 8;  // doubles per thread in the partial-sum arrays (a cache line)
  // compute_forces for the particle range t (engine_forces.cpp): loads of the beams with
  // their i end in it (and the breaks found), of the beams with only j in it, of the contact
  // pairs (returns their dissipated power [W]), of the wall (stores the range's partial sums);
  // then, after all ranges, the sums and the commit of the breaks.
  void own_beam_loads(int t);
  void cross_beam_loads(int t);
  double pair_loads(int t);
  void wall_loads(int t, double p_diss);
  void commit_loads();
  void heal();
  /// Per-thread buffers (breaks, heals, partial sums) for threads_ threads.
  void size_thread_buffers();
  /// Neighbour-list check and rebuild (once a step: the step calls it before healing,
  /// compute_forces otherwise).
  void update_neighbour_list();
  /// Beam k's pair is pressed (healing) while its centres are closer than this [m]: the
  /// touching distance, or (pressed_below_rest_length) the beam's last rest length.
  double pressed_distance(std::int64_t k) const {
    return pressed_below_rest_ ? b_.rest_length[k] : s_.radius[b_.i[k]] + s_.radius[b_.j[k]];
  }
  /// Distance between the centres of beam k's particles [m].
  double beam_span(std::int64_t k) const { return norm(s_.x[b_.j[k]] - s_.x[b_.i[k]]); }
  /// After a neighbour-list build: marks the broken beams that cannot be pressed before
  /// the next build dormant, so heal skips them.
  void mark_dormant();
  /// The predictor's list check: the common translation c [m] the particles' displacements
  /// since the build are measured from (list_mean_ + list_step_: the mean displacement
  /// predicted for this step; any c keeps the list exact, NeighbourList::margin), and
  /// after the pass the new mean from the per-thread sums in partial_ [0, 3) and whether
  /// some particle left its margin (partial_ [3]).
  V3 list_centre() const { return list_mean_ + list_step_; }
  void finish_list_check(V3 tail_sum, bool tail_moved);
  void remove_broken_loads();
  void discover_touching_pairs();
  void step_verlet();
  void step_gear();
  void gear_init();
  void check_finite(bool bad) const;
  void check_stable_step();  // after a list build: dt against stable_time_step_now
  /// A velocity Verlet bound (time_step.hpp) as this engine's integrator's: halved for Gear.
  StableStep for_integrator(StableStep verlet) const;
  void build_partition();  // equal particle ranges and per-range beam lists (set-up, restore)
  void assign_ranges();    // per-range beam lists for the ranges part_
  /// After a neighbour-list build: ranges of equal force-loop work (beams, listed and
  /// touching pairs).
  void rebalance();
  void add_to_partition(std::int32_t k);
  void split_pairs();  // per-range pair bounds and cross lists (after each list build)
  int owner(std::int32_t i) const;

  Scene scene_;
  ParticleState s_;
  BeamSet b_;
  BeamMaterial mat_;
  ContactLaw law_;
  NeighbourList nl_;
  StableStep bound_;
  double bound_seen_ = 0.0;  // stable_step_seen
  bool guard_step_ = true;   // check_stable_step on (off after set_time_step)
  double dt_ = 0.0;
  std::int64_t step_ = 0;
  double time_ = 0.0;
  int threads_ = 1;

  bool healing_ = false;
  double healing_time_ = 0.0;
  bool any_touching_ = false;
  bool pressed_below_rest_ = false;  // healing.pressed_below_rest_length
  bool disorder_ = false;
  double eps_th_ = 0.02;
  double theta_th_ = 0.0;  // [rad]
  bool gear_ = false;
  bool friction_ = false;

  // owner-computes split (engine.cpp): range t = particles [part_[t], part_[t+1])
  std::vector<std::int32_t> part_;
  std::vector<std::int32_t> cost_;  // rebalance: work per particle
  struct BeamRun {                  // beams first .. first + count - 1
    std::int32_t first, count;
  };
  // per range: beams with i in it, as runs (ascending)
  std::vector<std::vector<BeamRun>> own_beams_;
  std::vector<std::vector<std::int32_t>> cross_beams_;  // per range: beams with only j in it
  std::vector<std::int64_t> pair_lo_;                   // per range: first pair with i in it
  std::vector<std::vector<std::int32_t>> cross_pairs_;  // per range: pairs with only j in it
  bool list_updated_ = false;                           // update_neighbour_list ran this step
  // the predictor's list check (finish_list_check), used once by update_neighbour_list
  bool list_checked_ = false, list_moved_ = false;
  V3 list_mean_{};                  // mean displacement since the build at the last check [m]
  V3 list_step_{};                  // its change over the last step [m]
  std::int64_t split_builds_ = -1;  // neighbour build the split is for
  std::vector<std::vector<BreakRecord>> breaks_tl_;  // per thread
  mutable std::vector<double> partial_;              // per thread sums, padded
  std::vector<BreakRecord> last_breaks_;
  std::vector<std::int32_t> last_heals_;
  std::vector<std::uint8_t>
      dormant_;  // per beam: broken, not pressed before the next build (healing)
  std::vector<std::vector<std::int32_t>> heals_tl_;  // per thread: beams healing this step (heal)
  // heal's beam ranges [heal_lo_[t], heal_lo_[t + 1]), the last one to the end: equal shares
  // of the candidates at the last build (mark_dormant); they do not change results
  std::vector<std::int64_t> heal_lo_;
  std::unordered_map<std::uint64_t, std::int32_t> pair_beam_;  // any_touching_pair only
  // Gear scaled derivatives k = 2..5 in [k - 1] (translation, rotation); [0] stays empty:
  // the first, dt v and dt w, is carried by v and w (48 bytes a particle less)
  std::vector<V3> g_[5], h_[5];

  double dissipated_ = 0.0;
  double broken_energy_ = 0.0;
  std::int64_t broken_ = 0, broken_stretching_ = 0, healed_ = 0;
  double wall_force_ = 0.0;
  bool touching_wall_ = false;
};

}  // namespace fragkit::sim
