// The stop rule: the quiet window's bookkeeping, the largest fragment's membership and the
// rule on a running engine (stop_rule.hpp, docs/model.md §6).
#include "fragkit/sim/stop_rule.hpp"

#include <algorithm>
#include <cmath>

#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/fragments.hpp"

namespace fragkit::sim {
namespace {

// Drops the consumed head of a queue once it is large and more than half of it (amortised
// O(1), no allocation).
template <class T>
void compact(std::vector<T>& v, std::size_t& head) {
  if (head < 4096 || 2 * head < v.size()) return;
  v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(head));
  head = 0;
}

// Steps that cover the time t at dt; 1e-9: a t that is a whole number of steps is not rounded
// up by round-off.
double steps_covering(double t, double dt) { return std::ceil(t / dt * (1.0 - 1e-9)); }

// Steps a broken pressed pair needs to heal again: heal() accumulates dt per pressed step until
// pressed_time >= t_h: ceil(t_h / dt) steps, one more for round-off in the sum, one for the
// step after the break.
std::int64_t heal_lag_steps(double healing_time, double dt) {
  return static_cast<std::int64_t>(std::ceil(healing_time / dt)) + 2;
}

}  // namespace

std::int64_t quiet_window_steps(const IntegrationParams& ip, double dt) {
  const double by_time = steps_covering(ip.quiet_time, dt);
  return std::max<std::int64_t>(ip.quiet_steps, static_cast<std::int64_t>(by_time));
}

std::int64_t opening_lag_steps(const Scene& scene, double dt) {
  if (scene.integration.quiet_counts != QuietCounts::openings || !scene.healing.healing_time)
    return 0;
  return heal_lag_steps(*scene.healing.healing_time, dt);
}

std::int64_t split_persist_steps(const Scene& scene, double dt) {
  if (!scene.healing.healing_time) return 0;
  const auto by_time = static_cast<std::int64_t>(steps_covering(scene.integration.split_time, dt));
  return std::max(by_time, heal_lag_steps(*scene.healing.healing_time, dt));
}

QuietWindow::QuietWindow(QuietCounts counts, std::int64_t window, std::int64_t lag,
                         std::int64_t first_step)
    : counts_(counts),
      window_(std::max<std::int64_t>(window, 1)),
      lag_(lag),
      frontier_(first_step - 1) {}

bool QuietWindow::book(std::int64_t step, bool counting, std::span<const std::int32_t> broken,
                       std::span<const std::int32_t> healed,
                       std::span<const std::int32_t> heal_count) {
  counting_.push_back(counting ? 1 : 0);
  const bool immediate = counts_ != QuietCounts::openings || lag_ == 0 || heal_count.empty();
  if (immediate) {
    const bool event =
        !broken.empty() || (counts_ == QuietCounts::breaks_and_heals && !healed.empty());
    if (event) openings_.push_back(step);
  } else {
    for (const std::int32_t k : broken) pending_.push_back({k, heal_count[k], step});
  }
  // decide the oldest breaks: healed again (no opening), or open for lag_ steps (an opening)
  while (pending_head_ < pending_.size()) {
    const Pending& p = pending_[pending_head_];
    if (heal_count[p.beam] != p.heal_count) {
      ++pending_head_;
    } else if (step - p.step >= lag_) {
      if (openings_.size() == openings_head_ || openings_.back() != p.step)
        openings_.push_back(p.step);
      ++pending_head_;
    } else {
      break;
    }
  }
  compact(pending_, pending_head_);
  fold(pending_head_ < pending_.size() ? pending_[pending_head_].step - 1 : step);
  return full_;
}

bool QuietWindow::book(std::int64_t step, bool counting, bool event) {
  counting_.push_back(counting ? 1 : 0);
  if (event) openings_.push_back(step);
  fold(step);
  return full_;
}

void QuietWindow::fold(std::int64_t to) {
  while (frontier_ < to && !full_) {
    const std::int64_t s = ++frontier_;
    const bool counts = counting_[counting_head_++] != 0;
    if (openings_head_ < openings_.size() && openings_[openings_head_] == s) {
      quiet_ = 0;  // the step of an opening is not quiet
      ++openings_head_;
    } else if (counts) {
      full_ = ++quiet_ >= window_;
    }
  }
  compact(counting_, counting_head_);
  compact(openings_, openings_head_);
}

QuietWindow::State QuietWindow::state() const {
  State s;
  s.quiet = quiet_;
  s.frontier = frontier_;
  s.counting.assign(counting_.begin() + static_cast<std::ptrdiff_t>(counting_head_),
                    counting_.end());
  s.pending.assign(pending_.begin() + static_cast<std::ptrdiff_t>(pending_head_), pending_.end());
  s.openings.assign(openings_.begin() + static_cast<std::ptrdiff_t>(openings_head_),
                    openings_.end());
  return s;
}

void QuietWindow::restore(const State& s) {
  quiet_ = s.quiet;
  frontier_ = s.frontier;
  full_ = false;
  counting_ = s.counting;
  counting_head_ = 0;
  pending_ = s.pending;
  pending_head_ = 0;
  openings_ = s.openings;
  openings_head_ = 0;
}

void LargestFragment::refresh(const ParticleState& s, const BeamSet& beams) {
  const std::size_t n = s.size();
  link_fragments(n, beams, parent_);
  mass_.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    mass_[cluster_root(parent_, static_cast<std::int32_t>(i))] += s.mass[i];
  std::int32_t best = 0;  // most mass; ties: the lowest root, i.e. the lowest particle index
  for (std::size_t r = 1; r < n; ++r)
    if (mass_[r] > mass_[best]) best = static_cast<std::int32_t>(r);
  members_.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (cluster_root(parent_, static_cast<std::int32_t>(i)) == best)
      members_.push_back(static_cast<std::int32_t>(i));
}

bool FragmentPartition::update(std::size_t n, const BeamSet& beams, std::int64_t step,
                               std::int64_t persist) {
  link_fragments(n, beams, step, persist, parent_);
  const bool first = root_.size() != n;
  if (first) root_.assign(n, 0);
  bool changed = false;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t r = cluster_root(parent_, static_cast<std::int32_t>(i));
    changed = changed || r != root_[i];
    root_[i] = r;
  }
  return changed && !first;
}

bool LargestFragment::on_wall(const ParticleState& s) const {
  for (const std::int32_t i : members_)
    if (s.radius[i] - s.x[i].z > 0.0) return true;  // overlap with the wall z = 0, as the engine
  return false;
}

StopRule::StopRule(const Engine& e)
    : window_(e.scene().integration.quiet_counts,
              quiet_window_steps(e.scene().integration, e.time_step()),
              opening_lag_steps(e.scene(), e.time_step()), e.step_count() + 1),
      contact_(e.touching_wall()),
      fragments_(e.scene().integration.quiet_counts == QuietCounts::fragments),
      persist_(split_persist_steps(e.scene(), e.time_step())) {
  broken_.reserve(4096);
  if (fragments_) {
    partition_.update(e.state().size(), e.beams(), e.step_count(), persist_);
    partition_step_ = e.step_count();
  }
}

bool StopRule::partition_changed(const Engine& e, bool counting) {
  const std::int64_t step = e.step_count();
  if (!e.last_breaks().empty() || !e.last_heals().empty()) last_event_step_ = step;
  // unchanged since the last check unless an event came after it or a break's D steps ended
  // after it (a break at b ends at b + D)
  if (last_event_step_ < 0 || last_event_step_ <= partition_step_ - persist_) return false;
  // an empty window that does not count cannot be restarted: the next check that matters
  // compares with the partition of the last one (a change in between is booked then)
  if (!counting && window_.quiet() == 0) return false;
  const bool may_fill = counting && window_.quiet() + 1 >= window_.window();
  if (step - partition_step_ < kMembershipRefreshSteps && !may_fill) return false;
  partition_step_ = step;
  return partition_.update(e.state().size(), e.beams(), step, persist_);
}

bool StopRule::after_step(const Engine& e) {
  contact_ = contact_ || e.touching_wall();
  bool counting = false;
  if (contact_ && !e.touching_wall()) {
    counting = true;  // nothing touches the wall, so no part of the largest fragment does
  } else if (contact_) {
    const std::int64_t step = e.step_count(), events = e.broken() + e.healed();
    if (refreshed_step_ < 0 ||
        (events != refreshed_events_ && step - refreshed_step_ >= kMembershipRefreshSteps)) {
      largest_.refresh(e.state(), e.beams());
      refreshed_step_ = step;
      refreshed_events_ = events;
    }
    counting = !largest_.on_wall(e.state());
  }
  if (fragments_) return window_.book(e.step_count(), counting, partition_changed(e, counting));
  broken_.clear();
  for (const BreakRecord& r : e.last_breaks()) broken_.push_back(r.beam);
  return window_.book(e.step_count(), counting, broken_, e.last_heals(), e.beams().heal_count);
}

StopRule::State StopRule::state() const {
  State s;
  s.window = window_.state();
  s.contact = contact_;
  s.members = largest_.members();
  s.refreshed_step = refreshed_step_;
  s.refreshed_events = refreshed_events_;
  s.partition = partition_.roots();
  s.partition_step = partition_step_;
  s.last_event_step = last_event_step_;
  return s;
}

void StopRule::restore(const State& s) {
  window_.restore(s.window);
  contact_ = s.contact;
  largest_.set_members(s.members);
  refreshed_step_ = s.refreshed_step;
  refreshed_events_ = s.refreshed_events;
  if (fragments_) {  // a state without a partition keeps the one of the constructor
    if (!s.partition.empty()) partition_.set_roots(s.partition);
    partition_step_ = s.partition_step;
    last_event_step_ = s.last_event_step;
  }
}

}  // namespace fragkit::sim
