// Engine::state_snapshot and Engine::restore: the engine's dynamic state as plain data.
#include <string>

#include "fragkit/error.hpp"
#include "fragkit/sim/engine.hpp"

namespace fragkit::sim {
namespace {

void check_length(const char* field, std::size_t got, std::size_t want) {
  if (got != want)
    throw Error::data("Engine::restore", std::string("EngineState::") + field + " has " +
                                             std::to_string(got) + " entries, expected " +
                                             std::to_string(want));
}

void check_indices(const char* field, const std::vector<std::int32_t>& v, std::size_t n) {
  for (const std::int32_t i : v)
    if (i < 0 || static_cast<std::size_t>(i) >= n)
      throw Error::data("Engine::restore", std::string("EngineState::") + field + " holds " +
                                               std::to_string(i) + ", outside [0, " +
                                               std::to_string(n) + ")");
}

// The state's columns fit an engine of n particles with these optional beam columns.
void check_state(const EngineState& st, std::size_t n, bool disorder, bool healing) {
  check_length("radius", st.radius.size(), n);
  check_length("x", st.x.size(), n);
  check_length("v", st.v.size(), n);
  check_length("q", st.q.size(), n);
  check_length("w", st.w.size(), n);
  check_length("f", st.f.size(), n);
  check_length("m", st.m.size(), n);
  const bool gear = !st.gear_g[0].empty();
  for (int k = 0; k < 4; ++k) {
    check_length("gear_g", st.gear_g[k].size(), gear ? n : 0);
    check_length("gear_h", st.gear_h[k].size(), gear ? n : 0);
  }
  const BeamSet& b = st.beams;
  const std::size_t nb = b.i.size(), nd = disorder ? nb : 0, nh = healing ? nb : 0;
  check_length("beams.j", b.j.size(), nb);
  check_length("beams.rest_length", b.rest_length.size(), nb);
  check_length("beams.frame_i", b.frame_i.size(), nb);
  check_length("beams.frame_j", b.frame_j.size(), nb);
  check_length("beams.intact", b.intact.size(), nb);
  check_length("beams.threshold_strain", b.threshold_strain.size(), nd);
  check_length("beams.threshold_bending", b.threshold_bending.size(), nd);
  check_length("beams.broken_step", b.broken_step.size(), nh);
  check_length("beams.pressed_time", b.pressed_time.size(), nh);
  check_length("beams.heal_count", b.heal_count.size(), nh);
  check_length("dormant", st.dormant.size(), nh);
  check_indices("beams.i", b.i, n);
  check_indices("beams.j", b.j, n);
  check_length("pair_second", st.pair_second.size(), st.pair_first.size());
  check_indices("pair_first", st.pair_first, n);
  check_indices("pair_second", st.pair_second, n);
  check_length("reference_positions", st.reference_positions.size(), n);
  if (st.threads < 1 || st.threads > 4096)
    throw Error::data("Engine::restore", "EngineState::threads = " + std::to_string(st.threads) +
                                             ", expected 1 to 4096");
  const std::vector<std::int32_t>& r = st.thread_ranges;
  bool ok = r.empty() || (r.front() == 0 && r.back() == static_cast<std::int32_t>(n));
  for (std::size_t t = 1; t < r.size(); ++t) ok = ok && r[t - 1] <= r[t];
  if (!ok)
    throw Error::data("Engine::restore",
                      "EngineState::thread_ranges is not ascending from 0 to " + std::to_string(n));
}

}  // namespace

EngineState Engine::state_snapshot() const {
  EngineState st;
  st.step = step_;
  st.time = time_;
  st.time_step = dt_;
  st.stable_step = bound_;
  st.stable_step_seen = bound_seen_;
  st.threads = threads_;
  st.dissipated = dissipated_;
  st.broken_energy = broken_energy_;
  st.broken = broken_;
  st.broken_stretching = broken_stretching_;
  st.healed = healed_;
  st.wall_force = wall_force_;
  st.touching_wall = touching_wall_;
  st.radius = s_.radius;
  st.x = s_.x;
  st.v = s_.v;
  st.q = s_.q;
  st.w = s_.w;
  st.f = s_.f;
  st.m = s_.m;
  if (gear_ && !g_[1].empty())
    for (int k = 1; k < 5; ++k) {  // g2..g5 (the first is v, w)
      st.gear_g[k - 1] = g_[k];
      st.gear_h[k - 1] = h_[k];
    }
  st.beams = b_;
  st.dormant = dormant_;
  st.pair_first = nl_.first();
  st.pair_second = nl_.second();
  st.reference_positions = nl_.reference_positions();
  st.neighbour_builds = nl_.builds();
  st.list_mean = list_mean_;
  st.list_step = list_step_;
  st.thread_ranges = part_;
  return st;
}

void Engine::restore(const EngineState& st) {
  const std::size_t n = s_.size();
  check_state(st, n, disorder_, healing_);
  for (std::size_t i = 0; i < n; ++i)
    if (st.radius[i] != s_.radius[i])
      throw Error::data("Engine::restore", "EngineState::radius differs from the engine's");
  step_ = st.step;
  time_ = st.time;
  dt_ = st.time_step;
  bound_ = st.stable_step;
  bound_seen_ = st.stable_step_seen;
  threads_ = st.threads;  // same thread count: same force summation order
  size_thread_buffers();
  dissipated_ = st.dissipated;
  broken_energy_ = st.broken_energy;
  broken_ = st.broken;
  broken_stretching_ = st.broken_stretching;
  healed_ = st.healed;
  wall_force_ = st.wall_force;
  touching_wall_ = st.touching_wall;
  s_.x = st.x;
  s_.v = st.v;
  s_.q = st.q;
  s_.w = st.w;
  s_.f = st.f;
  s_.m = st.m;
  g_[0] = {};
  h_[0] = {};
  for (int k = 1; k < 5; ++k) {
    g_[k] = st.gear_g[k - 1];
    h_[k] = st.gear_h[k - 1];
  }
  b_ = st.beams;
  b_.material = mat_;
  dormant_ = st.dormant;
  pair_beam_.clear();
  if (any_touching_)
    for (std::size_t k = 0; k < b_.size(); ++k)
      pair_beam_[(static_cast<std::uint64_t>(static_cast<std::uint32_t>(b_.i[k])) << 32) |
                 static_cast<std::uint32_t>(b_.j[k])] = static_cast<std::int32_t>(k);
  nl_.restore(st.pair_first, st.pair_second, st.reference_positions, st.neighbour_builds,
              s_.radius);
  list_mean_ = st.list_mean;
  list_step_ = st.list_step;
  list_checked_ = false;
  build_partition();  // this thread count, these beams; pairs are split at the next evaluation
  if (st.thread_ranges.size() == part_.size()) {  // else the equal split until the next build
    part_ = st.thread_ranges;
    assign_ranges();
  }
  last_breaks_.clear();
  last_heals_.clear();
}

}  // namespace fragkit::sim
