// The stop rule of an impact run (docs/model.md §6), paper: the run stops once nothing has
// happened for a while after the impact. Here "a while" is a window of
//   W = max(quiet_steps, ceil(quiet_time / dt)) counted steps,
// so that it does not shrink with dt, and a step counts only after the first wall contact and
// while no particle of the largest fragment touches the wall (the sphere's rebound is part of
// the impact; debris lying on the wall is not). Which events restart the window is
// integration.quiet_counts:
//   openings          a break, unless the beam heals again within L = ceil(t_h / dt) + 2 steps
//                     (a pair flickering broken/healed is no crack); without healing every break
//   breaks            every break
//   breaks_and_heals  every break and every heal
//   fragments         every change of the fragment partition (FragmentPartition): a fragment
//                     that splits, once the beams that held it stayed broken D steps, or two
//                     that join; breaks and heals inside a fragment are not events
// An opening is known only L steps after its break, so the window is resolved up to a
// frontier: every step before the oldest break still undecided (at most L steps back). The run
// stops at the first step at which the resolved window is full; without undecided breaks that
// is the step the window fills. The largest fragment's membership is refreshed by union-find
// only when beams broke or healed since the last refresh, and then at most every
// kMembershipRefreshSteps steps, and only in steps in which some particle touches the wall
// (otherwise none of it does); bench_sim_step measures its cost (BM_StopRule*). Under
// fragments the partition is compared on the same cadence, when an event or the end of a
// break's D steps may have changed it, and in every counted step that could fill the window,
// so a change is booked at most kMembershipRefreshSteps - 1 steps late and never missed; not
// while the window is empty and the step does not count (a change then is booked at the
// next check, within kMembershipRefreshSteps of the first step that counts).
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/state.hpp"

namespace fragkit::sim {

class Engine;

/// The quiet window's counter: which events restart it and when the window is full. Pure
/// bookkeeping (no engine), so a scripted series of events can test it.
class QuietWindow {
 public:
  /// One undecided break: beam index, step and the beam's heal count when it broke.
  struct Pending {
    std::int32_t beam = 0;
    std::int32_t heal_count = 0;
    std::int64_t step = 0;
  };

  QuietWindow() = default;
  /// window: W [steps] (>= 1); lag: L [steps], the time a break has to heal before it counts
  /// as an opening (only read with QuietCounts::openings; 0 = every break is an opening);
  /// first_step: the step the first book() call books.
  QuietWindow(QuietCounts counts, std::int64_t window, std::int64_t lag,
              std::int64_t first_step = 1);

  /// Books step `step` (one more than the last one booked). counting: the step counts
  /// (after first contact, largest fragment off the wall); broken, healed: beams that broke
  /// and healed in the step; heal_count: every beam's heal count after the step (BeamSet::
  /// heal_count; may be empty without healing). Returns true once the window is full.
  bool book(std::int64_t step, bool counting, std::span<const std::int32_t> broken,
            std::span<const std::int32_t> healed, std::span<const std::int32_t> heal_count);
  /// Books step `step` whose events the caller decided: event = it restarts the window (the
  /// fragments mode; with lag 0 only).
  bool book(std::int64_t step, bool counting, bool event);

  bool full() const { return full_; }
  std::int64_t window() const { return window_; }  ///< W [steps]
  std::int64_t lag() const { return lag_; }        ///< L [steps]
  /// Counted quiet steps up to the frontier.
  std::int64_t quiet() const { return quiet_; }
  /// Last step folded into quiet() (all breaks up to it decided).
  std::int64_t frontier() const { return frontier_; }

  // State for checkpoints: the counter, frontier, the counting flags of the steps after the
  // frontier, the undecided breaks and the steps of decided openings after the frontier.
  struct State {
    std::int64_t quiet = 0, frontier = 0;
    std::vector<std::uint8_t> counting;  ///< steps frontier + 1 ... last booked
    std::vector<Pending> pending;        ///< in step order
    std::vector<std::int64_t> openings;  ///< ascending
  };
  State state() const;
  void restore(const State& s);

 private:
  void fold(std::int64_t to);  // folds the steps (frontier_, to] into quiet_

  QuietCounts counts_ = QuietCounts::openings;
  std::int64_t window_ = 1, lag_ = 0;
  std::int64_t quiet_ = 0, frontier_ = 0;
  bool full_ = false;
  // queues as vectors with a head index (no allocation once they have grown)
  std::vector<std::uint8_t> counting_;  // steps frontier_ + 1 ..., from counting_head_
  std::size_t counting_head_ = 0;
  std::vector<Pending> pending_;
  std::size_t pending_head_ = 0;
  std::vector<std::int64_t> openings_;
  std::size_t openings_head_ = 0;
};

/// The particles of the largest fragment (most mass; ties: the one with the lowest particle
/// index, as label_fragments) and whether one of them touches the wall.
class LargestFragment {
 public:
  /// Finds the largest fragment over the intact beams (union-find, O(N + beams); allocates
  /// only on the first call).
  void refresh(const ParticleState& s, const BeamSet& beams);
  /// Some member overlaps the wall z = 0 (radius > z).
  bool on_wall(const ParticleState& s) const;
  const std::vector<std::int32_t>& members() const { return members_; }
  void set_members(std::vector<std::int32_t> m) { members_ = std::move(m); }

 private:
  std::vector<std::int32_t> members_;  // particle indices, ascending
  std::vector<std::int32_t> parent_;   // union-find workspace
  std::vector<double> mass_;           // per root
};

/// The fragment partition the fragments mode watches: union-find over the intact beams and
/// the beams broken less than `persist` steps ago (link_fragments), so that a split shows
/// only once it lasted that long, a join at once.
class FragmentPartition {
 public:
  /// Recomputes the partition at `step`; true if it differs from the last one (the first call
  /// only records it). O(N + beams); allocates only on the first call.
  bool update(std::size_t n, const BeamSet& beams, std::int64_t step, std::int64_t persist);
  /// Per particle the lowest particle index of its fragment; empty before the first update.
  const std::vector<std::int32_t>& roots() const { return root_; }
  void set_roots(std::vector<std::int32_t> r) { root_ = std::move(r); }

 private:
  std::vector<std::int32_t> root_, parent_;
};

/// Membership refresh cadence of the stop rule [steps] (see the file comment).
inline constexpr std::int64_t kMembershipRefreshSteps = 16;

/// The stop rule on a running engine: window and lag from the scene and dt, the largest
/// fragment's membership, first contact.
class StopRule {
 public:
  explicit StopRule(const Engine& e);
  /// Books the engine's last step; true when the run should stop.
  bool after_step(const Engine& e);

  const QuietWindow& window() const { return window_; }
  double window_time(double dt) const { return static_cast<double>(window_.window()) * dt; }

  /// Checkpoint state: the window, the membership and when it was refreshed.
  struct State {
    QuietWindow::State window;
    bool contact = false;
    std::vector<std::int32_t> members;
    std::int64_t refreshed_step = -1;     ///< step of the last refresh; < 0: never
    std::int64_t refreshed_events = -1;   ///< broken + healed at the last refresh
    std::vector<std::int32_t> partition;  ///< fragments mode: FragmentPartition::roots
    std::int64_t partition_step = -1;     ///< step of the last partition check
    std::int64_t last_event_step = -1;    ///< last step with a break or heal; < 0: none
  };
  State state() const;
  void restore(const State& s);

 private:
  // fragments mode: whether the partition changed in this step (checked as the file comment)
  bool partition_changed(const Engine& e, bool counting);

  QuietWindow window_;
  LargestFragment largest_;
  bool contact_ = false;
  std::int64_t refreshed_step_ = -1, refreshed_events_ = -1;
  std::vector<std::int32_t> broken_;  // beams broken in the step (reused)
  bool fragments_ = false;            // quiet_counts = fragments
  std::int64_t persist_ = 0;          // D [steps] (split_persist_steps)
  FragmentPartition partition_;
  std::int64_t partition_step_ = -1, last_event_step_ = -1;
};

/// W = max(quiet_steps, ceil(quiet_time / dt)) [steps].
std::int64_t quiet_window_steps(const IntegrationParams& ip, double dt);
/// L = ceil(t_h / dt) + 2 [steps] with healing and quiet_counts = openings, else 0.
std::int64_t opening_lag_steps(const Scene& scene, double dt);
/// D = max(ceil(split_time / dt), ceil(t_h / dt) + 2) [steps] with healing, else 0 (without
/// healing a split is final at once).
std::int64_t split_persist_steps(const Scene& scene, double dt);

}  // namespace fragkit::sim
