// Engine set-up, healing and the force evaluation (beams with breaking, contacts, wall).
#include "fragkit/sim/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "fragkit/error.hpp"
#include "fragkit/sim/beam_block.hpp"
#include "fragkit/sim/contact_block.hpp"
#include "fragkit/sim/sample_density.hpp"
#include "fragkit/sim/time_step.hpp"

namespace fragkit::sim {
namespace {

std::string format_g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::uint64_t pair_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

// Cuts [0, n) into `parts` ranges of equal total weight: for t = 1 .. parts - 1, cut(t, c)
// with c the first index after which the prefix weight reaches t / parts of the total (n if
// never). weight(k) >= 0.
template <class Weight, class Cut>
void equal_share_cuts(std::int64_t n, int parts, Weight weight, Cut cut) {
  std::int64_t total = 0;
  for (std::int64_t k = 0; k < n; ++k) total += weight(k);
  std::int64_t acc = 0;
  int t = 1;
  for (std::int64_t k = 0; k < n && t < parts; ++k) {
    acc += weight(k);
    while (t < parts && acc * parts >= total * t) cut(t++, k + 1);
  }
  while (t < parts) cut(t++, n);
}

}  // namespace

Engine::Engine(const Scene& scene, const Packing& packing, bool check_time_step) : scene_(scene) {
  const std::size_t n = packing.size();
  if (n == 0) throw Error::data("fragsim", "the packing has no particles");
  if (packing.radius.size() != n)
    throw Error::data("fragsim", "the packing has " + std::to_string(n) + " positions but " +
                                     std::to_string(packing.radius.size()) + " radii");
  for (std::size_t i = 0; i < n; ++i)
    if (!(packing.radius[i] > 0.0) || !std::isfinite(packing.radius[i]))
      throw Error::data("fragsim", "packing radius[" + std::to_string(i) +
                                       "] = " + format_g(packing.radius[i]) +
                                       ", expected a finite value > 0");
  s_ = make_state(packing, particle_density(scene.sample, packing));
  mat_ = {scene.beam.youngs_modulus, scene.beam.shear_modulus, scene.beam.diameter_ratio,
          scene.beam.law == "timoshenko" ? BeamLaw::timoshenko : BeamLaw::euler_bernoulli,
          scene.beam.shear_coefficient};
  law_ = ContactLaw::from_scene(scene.contact, scene.wall);
  healing_ = scene.healing.healing_time.has_value();
  healing_time_ = scene.healing.healing_time.value_or(0.0);
  any_touching_ = healing_ && scene.healing.any_touching_pair;
  pressed_below_rest_ = healing_ && scene.healing.pressed_below_rest_length;
  eps_th_ = scene.breaking.threshold_strain;
  theta_th_ = scene.breaking.threshold_bending_deg * std::numbers::pi / 180.0;
  disorder_ = scene.breaking.weibull_shape > 0.0;
  friction_ = law_.friction > 0.0;
  gear_ = scene.integration.integrator == Integrator::gear5;
  threads_ = scene.integration.threads > 0 ? scene.integration.threads : omp_get_max_threads();

  const std::size_t nb = packing.bonds.size();
  b_.reserve(nb, healing_);
  for (std::size_t k = 0; k < nb; ++k) {
    const auto [a, c] = packing.bonds[k];
    if (a < 0 || c < 0 || static_cast<std::size_t>(a) >= n || static_cast<std::size_t>(c) >= n ||
        a == c)
      throw Error::data("fragsim", "packing bond " + std::to_string(k) + " = (" +
                                       std::to_string(a) + ", " + std::to_string(c) +
                                       "): expected two different indices in [0, " +
                                       std::to_string(n) + ")");
    if (norm2(s_.x[c] - s_.x[a]) <= 0.0)
      throw Error::data("fragsim", "packing bond " + std::to_string(k) + ": particles " +
                                       std::to_string(a) + " and " + std::to_string(c) +
                                       " are at the same position");
    b_.add(s_, mat_, a, c, healing_);
  }
  if (disorder_)
    draw_weibull_thresholds(b_, eps_th_, theta_th_, scene.breaking.weibull_shape,
                            scene.breaking.disorder_seed);
  if (any_touching_)
    for (std::size_t k = 0; k < b_.size(); ++k)
      pair_beam_[pair_key(b_.i[k], b_.j[k])] = static_cast<std::int32_t>(k);
  if (healing_) {
    dormant_.assign(b_.size(), 0);
  }

  double rsum = 0.0;
  for (double r : s_.radius) rsum += r;
  nl_.set_skin(scene.integration.neighbour_skin * rsum / static_cast<double>(n));

  build_partition();
  size_thread_buffers();
  last_breaks_.reserve(4096);
  last_heals_.reserve(4096);

  bound_ = for_integrator(stable_time_step(s_, b_, mat_, law_, 2.0 * scene.impact.velocity));
  if (scene.integration.time_step) {
    const double dt = *scene.integration.time_step;
    if (check_time_step && dt > bound_.bound)
      throw Error::parameter(
          "IntegrationParams", "time_step", dt,
          "time_step <= " + format_g(bound_.bound) +
              " s, the stable bound from the stiffest beam and contact (translational " +
              format_g(bound_.translational) + " s, rotational " + format_g(bound_.rotational) +
              " s); omit time_step for automatic");
    dt_ = dt;
  } else {
    dt_ = scene.integration.safety * bound_.bound;
  }
  guard_step_ = check_time_step;
  bound_seen_ = bound_.bound;
  refresh();
}

void Engine::size_thread_buffers() {
  breaks_tl_.assign(threads_, {});
  for (auto& v : breaks_tl_) v.reserve(1024);
  heals_tl_.assign(healing_ ? threads_ : 0, {});
  for (auto& v : heals_tl_) v.reserve(1024);
  partial_.assign(static_cast<std::size_t>(threads_) * kPad, 0.0);
}

void Engine::refresh() {
  nl_.build(s_, threads_);
  list_mean_ = list_step_ = {};
  list_checked_ = false;
  check_stable_step();
  rebalance();
  mark_dormant();
  last_breaks_.clear();
  compute_forces();
  remove_broken_loads();
  if (gear_) gear_init();
}

void Engine::remove_broken_loads() {
  const double c2 = 0.5 * dt_ * dt_;
  const bool gear_history = gear_ && !g_[1].empty();
  for (const BreakRecord& r : last_breaks_) {
    // the block kernel, as in compute_forces: exactly the loads that were added
    const std::int32_t idx[kBeamLanes] = {r.beam, r.beam, r.beam, r.beam};
    BeamBlock blk;
    beam_block_loads(b_, idx, s_, blk);
    const BeamLoads L = blk.loads(0);
    const std::int32_t i = b_.i[r.beam], j = b_.j[r.beam];
    s_.f[i] += L.f_j;
    s_.f[j] -= L.f_j;
    s_.m[i] -= L.m_i;
    s_.m[j] -= L.m_j;
    if (gear_history) {  // the scaled acceleration carries the load too
      g_[1][i] += (c2 * s_.inv_mass[i]) * L.f_j;
      g_[1][j] -= (c2 * s_.inv_mass[j]) * L.f_j;
      h_[1][i] -= (c2 * s_.inv_inertia[i]) * L.m_i;
      h_[1][j] -= (c2 * s_.inv_inertia[j]) * L.m_j;
    }
  }
}

void Engine::set_time_step(double dt) {
  if (gear_) {
    double scale = 1.0;
    for (int k = 0; k < 5; ++k) {
      scale *= dt / dt_;
      for (auto& v : g_[k]) v = scale * v;
      for (auto& v : h_[k]) v = scale * v;
    }
  }
  dt_ = dt;
  guard_step_ = false;
}

StableStep Engine::for_integrator(StableStep verlet) const {
  if (gear_) {
    // Gear's stability region is smaller than Verlet's: on a thermal bonded ball its energy
    // error is 2e-3 at 0.5x and 0.23 at 0.7x the Verlet bound (Verlet: 4e-4, 1e-3)
    verlet.bound *= 0.5;
    verlet.translational *= 0.5;
    verlet.rotational *= 0.5;
  }
  return verlet;
}

void Engine::check_stable_step() {
  if (!guard_step_) return;
  const StableStep now =
      for_integrator(stable_time_step_now(s_, b_, mat_, law_, nl_.first(), nl_.second()));
  bound_seen_ = std::min(bound_seen_, now.bound);
  if (dt_ <= now.bound) return;
  throw Error::numerical(
      "fragsim",
      "time step " + format_g(dt_) + " s exceeds the stable bound " + format_g(now.bound) +
          " s of the state at step " + std::to_string(step_) + " (t = " + format_g(time_) +
          " s; translational " + format_g(now.translational) + " s, rotational " +
          format_g(now.rotational) +
          " s): contacts pressed deeper than the set-up bound assumed (" + format_g(bound_.bound) +
          " s for impacts at up to 2 x impact.velocity)."
          " Lower integration.safety (now " +
          format_g(scene_.integration.safety) + ") or set a smaller integration.time_step");
}

void Engine::check_finite(bool bad) const {
  if (!bad) return;
  // positions first: a NaN spreads to the neighbours' velocities through the forces
  const std::vector<V3>* cols[3] = {&s_.x, &s_.v, &s_.w};
  const char* names[3] = {"position [m]", "velocity [m/s]", "angular velocity [rad/s]"};
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < s_.size(); ++i) {
      const V3 val = (*cols[c])[i];
      if (std::isfinite(val.x + val.y + val.z)) continue;
      throw Error::numerical("fragsim", "blow-up at step " + std::to_string(step_) +
                                            " (t = " + format_g(time_) + " s): particle " +
                                            std::to_string(i) + " has a non-finite " + names[c] +
                                            " (" + format_g(val.x) + ", " + format_g(val.y) + ", " +
                                            format_g(val.z) + "); time step " + format_g(dt_) +
                                            " s, stable bound " + format_g(bound_.bound) + " s");
    }
}

void Engine::heal() {
  last_heals_.clear();
  if (!healing_) return;
  // The candidates are the broken beams, dormant ones skipped (mark_dormant: not pressed
  // before the next neighbour-list build). Pass 1, in parallel over beam ranges (each
  // candidate reads positions and writes only its own columns): pressed time, and the
  // candidates that heal now, per range in beam order; pass 2: heal them in beam order.
  const std::int64_t nb = static_cast<std::int64_t>(b_.size());
  const int nt = nb > 4096 ? threads_ : 1;
  const bool shares = nt > 1 && heal_lo_.size() == static_cast<std::size_t>(nt) + 1;
  auto lo = [&](int t) {
    if (t == 0) return std::int64_t{0};
    if (t == nt) return nb;
    return shares ? std::min(heal_lo_[t], nb) : nb * t / nt;
  };
#pragma omp parallel num_threads(nt)
  for (int t = omp_get_thread_num(); t < nt; t += omp_get_num_threads()) {
    auto& out = heals_tl_[t];
    out.clear();
    for (std::int64_t k = lo(t); k < lo(t + 1); ++k) {
      if (b_.intact[k] || dormant_[k]) continue;
      if (b_.broken_step[k] >= step_) continue;  // never heal in the step a beam broke
      if (beam_span(k) < pressed_distance(k)) {
        b_.pressed_time[k] += dt_;
        // Healing, paper: pressed longer than t_h -> new undeformed beam (zero force)
        if (b_.pressed_time[k] >= healing_time_) out.push_back(static_cast<std::int32_t>(k));
      } else {
        b_.pressed_time[k] = 0.0;
      }
    }
  }
  for (int t = 0; t < nt; ++t)
    for (const std::int32_t k : heals_tl_[t]) {
      b_.reset_undeformed(s_, mat_, k);
      b_.pressed_time[k] = 0.0;
      ++b_.heal_count[k];
      ++healed_;
      last_heals_.push_back(k);
    }
}

void Engine::mark_dormant() {
  if (!healing_) return;
  // dormant: apart by more than the pressed distance + m_i + m_j at this build, so (list
  // rule: no span changes by more than the two ends' margins until the next build) not
  // pressed before it; their pressed time is 0, as heal would set it now
  const std::int64_t nb = static_cast<std::int64_t>(b_.size());
#pragma omp parallel for num_threads(threads_) schedule(static) if (nb > 4096)
  for (std::int64_t k = 0; k < nb; ++k) {
    dormant_[k] = 0;
    if (b_.intact[k]) continue;
    const double reach = 1.001 * (nl_.margin(b_.i[k]) + nl_.margin(b_.j[k]));
    if (beam_span(k) >= pressed_distance(k) + reach) {
      dormant_[k] = 1;
      b_.pressed_time[k] = 0.0;
    }
  }
  // heal's ranges: the candidates (broken, not dormant) crowd where the sphere is crushed
  heal_lo_.assign(static_cast<std::size_t>(threads_) + 1, nb);
  heal_lo_[0] = 0;
  equal_share_cuts(
      nb, threads_, [&](std::int64_t k) { return std::int64_t{!b_.intact[k] && !dormant_[k]}; },
      [&](int t, std::int64_t c) { heal_lo_[t] = c; });
}

void Engine::update_neighbour_list() {
  list_updated_ = true;
  const std::size_t n = s_.size();
  // the predictor's check (finish_list_check) when the step made one, else the exact one
  bool rebuild = nl_.reference_positions().size() != n;
  if (!rebuild && n >= 2) rebuild = list_checked_ ? list_moved_ : nl_.needs_rebuild(s_);
  list_checked_ = false;
  if (rebuild) {
    nl_.build(s_, threads_);
    list_mean_ = {};  // displacements count from the new reference
    // the bound of the state now costs about a step: every 8th build (the contacts change
    // little between builds; blow-ups in between are caught by the NaN and energy checks)
    if (nl_.builds() % 8 == 0) check_stable_step();
    rebalance();
    mark_dormant();
  }
  if (split_builds_ != nl_.builds()) split_pairs();
}

void Engine::discover_touching_pairs() {
  const auto& pi = nl_.first();
  const auto& pj = nl_.second();
  for (std::size_t p = 0; p < pi.size(); ++p) {
    const std::int32_t i = pi[p], j = pj[p];
    const double rr = s_.radius[i] + s_.radius[j];
    if (norm2(s_.x[j] - s_.x[i]) >= rr * rr) continue;
    const auto [it, inserted] =
        pair_beam_.try_emplace(pair_key(i, j), static_cast<std::int32_t>(b_.size()));
    if (!inserted) continue;
    b_.add(s_, mat_, i, j, true);
    const std::size_t k = b_.size() - 1;
    b_.intact[k] = 0;  // a candidate: it carries load only once it heals
    if (pressed_below_rest_) b_.rest_length[k] = rr;  // never bonded: pressed = overlapping
    b_.broken_step[k] = -1;  // never broke: no split for the stop rule (link_fragments)
    if (disorder_) {
      b_.threshold_strain.push_back(eps_th_);
      b_.threshold_bending.push_back(theta_th_);
    }
    dormant_.push_back(0);
    add_to_partition(static_cast<std::int32_t>(k));
  }
}

int Engine::owner(std::int32_t i) const {
  // part_ is ascending; ranges are few (one per thread)
  int t = 0;
  while (i >= part_[t + 1]) ++t;
  return t;
}

void Engine::build_partition() {
  const std::int64_t n = static_cast<std::int64_t>(s_.size());
  part_.resize(static_cast<std::size_t>(threads_) + 1);
  for (int t = 0; t <= threads_; ++t) part_[t] = static_cast<std::int32_t>(n * t / threads_);
  own_beams_.resize(threads_);
  cross_beams_.resize(threads_);
  cross_pairs_.resize(threads_);
  pair_lo_.assign(static_cast<std::size_t>(threads_) + 1, 0);
  cost_.reserve(s_.size());
  assign_ranges();
  for (auto& v : cross_beams_) v.reserve(2 * v.size() + 1024);  // room for rebalanced ranges
}

void Engine::assign_ranges() {
  for (auto& v : own_beams_) v.clear();
  for (auto& v : cross_beams_) v.clear();
  for (std::size_t k = 0; k < b_.size(); ++k) add_to_partition(static_cast<std::int32_t>(k));
  split_builds_ = -1;  // pairs are split at the next evaluation
}

void Engine::rebalance() {
  const std::int64_t n = static_cast<std::int64_t>(s_.size());
  if (threads_ < 2 || n < 64 * threads_) return;
  // work of the force loop per particle, for the range owning it: its intact beams and its
  // listed pairs (as first end), those touching at the build once more for the full contact
  // kernel. Weights from a profile of the first 30 us of the default impact at N = 24 000 in
  // units of a listed pair's pre-filter: a beam 7, a touching pair 4 more. Breaking and
  // healing move work between ranges during an impact (the crushed side loses beams and
  // gains contacts).
  cost_.assign(s_.size(), 0);
  for (std::size_t k = 0; k < b_.size(); ++k) cost_[b_.i[k]] += b_.intact[k] ? 7 : 0;
  for (const std::int32_t i : nl_.first()) cost_[i] += 1;
  for (std::size_t i = 0; i < s_.size(); ++i) cost_[i] += 4 * nl_.touching(i);
  bool changed = false;
  equal_share_cuts(
      n, threads_, [&](std::int64_t i) { return std::int64_t{cost_[i]}; },
      [&](int t, std::int64_t c) {
        const auto split = static_cast<std::int32_t>(c);
        changed = changed || part_[t] != split;
        part_[t] = split;
      });
  if (changed) assign_ranges();
}

void Engine::add_to_partition(std::int32_t k) {
  const int ti = owner(b_.i[k]), tj = owner(b_.j[k]);
  // packers order beams by i: one run per range, unless healing appends
  auto& runs = own_beams_[ti];
  if (!runs.empty() && runs.back().first + runs.back().count == k)
    ++runs.back().count;
  else
    runs.push_back({k, 1});
  if (tj != ti) cross_beams_[tj].push_back(k);
}

void Engine::split_pairs() {
  const auto& pi = nl_.first();
  const auto& pj = nl_.second();
  // pairs come in ascending order of their first particle (NeighbourList::build)
  for (int t = 0; t <= threads_; ++t)
    pair_lo_[t] = std::lower_bound(pi.begin(), pi.end(), part_[t]) - pi.begin();
  for (auto& v : cross_pairs_) v.clear();
  if (threads_ > 1)
    for (std::size_t p = 0; p < pi.size(); ++p) {
      const int ti = owner(pi[p]), tj = owner(pj[p]);
      if (tj != ti) cross_pairs_[tj].push_back(static_cast<std::int32_t>(p));
    }
  split_builds_ = nl_.builds();
}

namespace {
template <class T>
std::size_t cap(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

std::size_t Engine::memory_bytes() const {
  std::size_t m = cap(s_.x) + cap(s_.v) + cap(s_.q) + cap(s_.w) + cap(s_.radius) + cap(s_.mass) +
                  cap(s_.inertia) + cap(s_.inv_mass) + cap(s_.inv_inertia) + cap(s_.f) + cap(s_.m);
  m += cap(b_.i) + cap(b_.j) + cap(b_.rest_length) + cap(b_.frame_i) + cap(b_.frame_j) +
       cap(b_.intact) + cap(b_.threshold_strain) + cap(b_.threshold_bending) + cap(b_.broken_step) +
       cap(b_.pressed_time) + cap(b_.heal_count);
  for (const auto& v : own_beams_) m += cap(v);
  for (const auto& v : cross_beams_) m += cap(v);
  for (const auto& v : cross_pairs_) m += cap(v);
  m += cap(cost_);
  for (int k = 0; k < 5; ++k) m += cap(g_[k]) + cap(h_[k]);
  m += cap(dormant_) + nl_.memory_bytes();
  for (const auto& v : heals_tl_) m += cap(v);
  return m;
}

Energies Engine::energies() const {
  const std::int64_t n = static_cast<std::int64_t>(s_.size());
  const std::int64_t nb = static_cast<std::int64_t>(b_.size());
  const std::int64_t np = static_cast<std::int64_t>(nl_.size());
  const std::int32_t* pi = nl_.first().data();
  const std::int32_t* pj = nl_.second().data();
  std::vector<double>& part = partial_;
  for (int t = 0; t < threads_; ++t)
    std::fill_n(&part[t * kPad + 3], 4, 0.0);  // if fewer threads run
#pragma omp parallel num_threads(threads_)
  {
    const int t = omp_get_thread_num();
    double et = 0.0, er = 0.0, eb = 0.0, ec = 0.0;
#pragma omp for schedule(static) nowait
    for (std::int64_t i = 0; i < n; ++i) {
      et += 0.5 * s_.mass[i] * norm2(s_.v[i]);
      er += 0.5 * s_.inertia[i] * norm2(s_.w[i]);
      const double xi = s_.radius[i] - s_.x[i].z;
      if (xi > 0.0) ec += hertz_energy(law_.e_star_wall, s_.radius[i], xi);
    }
    {  // intact beams of this thread's range, kBeamLanes a block (beam_block.hpp), in order
      const int nt = omp_get_num_threads();
      std::int32_t idx[kBeamLanes];
      BeamBlock blk;
      int fill = 0;
      auto block = [&] {
        for (int l = fill; l < kBeamLanes; ++l) idx[l] = idx[0];
        beam_block_loads(b_, idx, s_, blk, true);
        for (int l = 0; l < fill; ++l) eb += blk.energy[l];
        fill = 0;
      };
      for (std::int64_t k = nb * t / nt; k < nb * (t + 1) / nt; ++k) {
        idx[fill] = static_cast<std::int32_t>(k);
        fill += b_.intact[k] != 0;
        if (fill == kBeamLanes) block();
      }
      if (fill > 0) block();
    }
#pragma omp for schedule(static) nowait
    for (std::int64_t p = 0; p < np; ++p) {
      const std::int32_t i = pi[p], j = pj[p];
      const double rsum = s_.radius[i] + s_.radius[j];
      const double d = norm(s_.x[j] - s_.x[i]);
      if (d < rsum)
        ec += hertz_energy(law_.e_star_pair, s_.radius[i] * s_.radius[j] / rsum, rsum - d);
    }
    part[t * kPad + 3] = et;
    part[t * kPad + 4] = er;
    part[t * kPad + 5] = eb;
    part[t * kPad + 6] = ec;
  }
  Energies e;
  for (int t = 0; t < threads_; ++t) {
    e.kinetic_translational += part[t * kPad + 3];
    e.kinetic_rotational += part[t * kPad + 4];
    e.beam_elastic += part[t * kPad + 5];
    e.contact_elastic += part[t * kPad + 6];
  }
  return e;
}

}  // namespace fragkit::sim
