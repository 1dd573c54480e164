// Engine::compute_forces: the loads of one evaluation (beams, contact pairs, wall) under the
// owner-computes split (engine.hpp), then the commit of the beams that broke.
#include <omp.h>

#include <algorithm>

#include "fragkit/sim/beam_block.hpp"
#include "fragkit/sim/contact_block.hpp"
#include "fragkit/sim/engine.hpp"

namespace fragkit::sim {

void Engine::compute_forces() {
  const int nt = threads_;
  if (!list_updated_) update_neighbour_list();  // the step does it before healing
  list_updated_ = false;
  for (auto& v : breaks_tl_) v.clear();

    // owner-computes: range t writes only f, m of its particles [lo, hi)
#pragma omp parallel num_threads(nt)
  for (int t = omp_get_thread_num(); t < nt; t += omp_get_num_threads()) {
    const std::int32_t lo = part_[t], hi = part_[t + 1];
    std::fill(s_.f.data() + lo, s_.f.data() + hi, V3{});
    std::fill(s_.m.data() + lo, s_.m.data() + hi, V3{});
    own_beam_loads(t);
    cross_beam_loads(t);
    const double p_diss = pair_loads(t);  // dissipated power [W]
    wall_loads(t, p_diss);
  }
  commit_loads();
}

void Engine::own_beam_loads(int t) {
  const std::int32_t hi = part_[t + 1];
  V3* F = s_.f.data();
  V3* M = s_.m.data();
  auto& brk = breaks_tl_[t];
  // beams in blocks of kBeamLanes intact ones (beam_block.hpp); the loads on i are summed
  // over its run of beams (beams are ordered by i) and added once, those on j in list order
  std::int32_t idx[kBeamLanes];
  BeamBlock blk;
  int fill = 0;
  double et[kBeamLanes], tt[kBeamLanes];
  std::fill(et, et + kBeamLanes, eps_th_);
  std::fill(tt, tt + kBeamLanes, theta_th_);
  std::int32_t cur = -1;  // particle whose i-loads are being summed
  V3 cur_f{}, cur_m{};
  auto own_block = [&] {
    for (int l = fill; l < kBeamLanes; ++l) idx[l] = idx[0];  // pad a short last block
    beam_block_loads(b_, idx, s_, blk);
    if (disorder_)
      for (int l = 0; l < kBeamLanes; ++l)
        et[l] = b_.threshold_strain[idx[l]], tt[l] = b_.threshold_bending[idx[l]];
    const int candidates = beam_block_break_candidates(blk, et, tt) & ((1 << fill) - 1);
    for (int l = 0; l < fill; ++l) {
      const std::int32_t k = idx[l];
      // paper Eq. (1); a beam that breaks still acts up to this instant (its loads are
      // removed by remove_broken_loads after the velocity update, so a break costs no
      // O(dt) energy error); it is marked broken after this loop, as the range owning j
      // reads it too
      if (candidates >> l & 1) {
        const BreakMode mode = breaking_test(blk.loads(l), et[l], tt[l]);
        if (mode != BreakMode::none) brk.push_back({k, mode, beam_loads<true>(b_, k, s_).energy});
      }
      const std::int32_t i = b_.i[k], j = b_.j[k];
      if (i != cur) {
        if (cur >= 0) F[cur] -= cur_f, M[cur] += cur_m;
        cur = i, cur_f = {}, cur_m = {};
      }
      cur_f += blk.f_j(l);
      cur_m += blk.m_i(l);
      if (j < hi) {  // j > i >= lo
        F[j] += blk.f_j(l);
        M[j] += blk.m_j(l);
      }
    }
    fill = 0;
  };
  // branch-free on intact (broken beams are scattered through the list)
  for (const BeamRun& run : own_beams_[t])
    for (std::int32_t k = run.first; k < run.first + run.count; ++k) {
      idx[fill] = k;
      fill += b_.intact[k] != 0;
      if (fill == kBeamLanes) own_block();
    }
  if (fill > 0) own_block();
  if (cur >= 0) F[cur] -= cur_f, M[cur] += cur_m;
}

// Beams with only their j end in range t: the loads on j, in list order.
void Engine::cross_beam_loads(int t) {
  V3* F = s_.f.data();
  V3* M = s_.m.data();
  std::int32_t idx[kBeamLanes];
  BeamBlock blk;
  int fill = 0;
  auto cross_block = [&] {
    for (int l = fill; l < kBeamLanes; ++l) idx[l] = idx[0];
    beam_block_loads(b_, idx, s_, blk);
    for (int l = 0; l < fill; ++l) {
      const std::int32_t j = b_.j[idx[l]];
      F[j] += blk.f_j(l);
      M[j] += blk.m_j(l);
    }
    fill = 0;
  };
  for (const std::int32_t k : cross_beams_[t]) {
    idx[fill] = k;
    fill += b_.intact[k] != 0;
    if (fill == kBeamLanes) cross_block();
  }
  if (fill > 0) cross_block();
}

double Engine::pair_loads(int t) {
  const std::int32_t hi = part_[t + 1];
  const std::int32_t* pi = nl_.first().data();
  const std::int32_t* pj = nl_.second().data();
  V3* F = s_.f.data();
  V3* M = s_.m.data();
  double p_diss = 0.0;  // dissipated power [W]
  // contact pairs: a cheap touching pre-filter over blocks of kPairLanes listed pairs
  // queues the touching ones in pair order; the full kernel (contact_block.hpp) runs on
  // kPairLanes queued pairs at a time, and their loads are added in pair order
  PairBlock pb;
  std::int32_t qi[2 * kPairLanes], qj[2 * kPairLanes];
  int queued = 0;
  auto flush = [&](int count, auto&& add) {
    for (int l = count; l < kPairLanes; ++l)
      qi[l] = qi[0], qj[l] = qj[0];  // pad a short last block
    pair_block_loads(s_, law_, friction_, qi, qj, pb);
    for (int l = 0; l < count; ++l)
      if (pb.touching[l]) add(qi[l], qj[l], l);
    for (int l = count; l < queued; ++l) qi[l - count] = qi[l], qj[l - count] = qj[l];
    queued -= count;
  };
  auto scan = [&](std::int64_t np, auto&& pair_at, auto&& add) {
    for (std::int64_t p0 = 0; p0 < np; p0 += kPairLanes) {
      const int count = static_cast<int>(std::min<std::int64_t>(kPairLanes, np - p0));
      std::int32_t bi[kPairLanes], bj[kPairLanes];
      for (int l = 0; l < kPairLanes; ++l) {
        const std::int64_t p = pair_at(l < count ? p0 + l : p0);
        bi[l] = pi[p], bj[l] = pj[p];
      }
      const int mask = pair_block_touching(s_, bi, bj) & ((1 << count) - 1);
      for (int l = 0; l < kPairLanes; ++l)  // branch-free: touching is unpredictable
        qi[queued] = bi[l], qj[queued] = bj[l], queued += mask >> l & 1;
      if (queued >= kPairLanes) flush(kPairLanes, add);
    }
    if (queued > 0) flush(queued, add);
  };
  scan(
      pair_lo_[t + 1] - pair_lo_[t], [&](std::int64_t q) { return pair_lo_[t] + q; },
      [&](std::int32_t i, std::int32_t j, int l) {
        p_diss += pb.power[l];
        F[i] -= pb.f_j(l);
        M[i] += pb.m_i(l);
        if (j < hi) {  // j > i >= lo
          F[j] += pb.f_j(l);
          M[j] += pb.m_j(l);
        }
      });
  const auto& cp = cross_pairs_[t];
  scan(
      static_cast<std::int64_t>(cp.size()),
      [&](std::int64_t q) { return static_cast<std::int64_t>(cp[q]); },
      [&](std::int32_t, std::int32_t j, int l) {
        F[j] += pb.f_j(l);
        M[j] += pb.m_j(l);
      });
  return p_diss;
}

void Engine::wall_loads(int t, double p_diss) {
  const std::int32_t lo = part_[t], hi = part_[t + 1];
  const double gamma_n = law_.normal_damping;
  const double e_wall = law_.e_star_wall;
  V3* F = s_.f.data();
  double wall = 0.0;
  double touch = 0.0;
  for (std::int32_t i = lo; i < hi; ++i) {
    const double xi = s_.radius[i] - s_.x[i].z;  // wall z = 0, normal +z
    if (xi > 0.0) {
      double fn = hertz_force(e_wall, s_.radius[i], xi);
      if (gamma_n > 0.0) {
        fn -= gamma_n * s_.mass[i] * s_.v[i].z;
        p_diss += gamma_n * s_.mass[i] * s_.v[i].z * s_.v[i].z;
      }
      F[i].z += fn;
      wall += fn;
      touch = 1.0;
    }
  }
  partial_[t * kPad + 0] = wall;
  partial_[t * kPad + 1] = p_diss;
  partial_[t * kPad + 2] = touch;
}

void Engine::commit_loads() {
  const int nt = threads_;
  double wall = 0.0, p_diss = 0.0;
  bool touch = false;
  for (int t = 0; t < nt; ++t) {
    wall += partial_[t * kPad + 0];
    p_diss += partial_[t * kPad + 1];
    touch = touch || partial_[t * kPad + 2] > 0.0;
  }
  wall_force_ = wall;
  touching_wall_ = touch;
  dissipated_ += p_diss * dt_;
  for (int t = 0; t < nt; ++t)
    for (const BreakRecord& r : breaks_tl_[t]) {
      b_.intact[r.beam] = 0;
      if (healing_) {
        b_.broken_step[r.beam] = step_;
        b_.pressed_time[r.beam] = 0.0;
      }
      last_breaks_.push_back(r);
      ++broken_;
      if (r.mode == BreakMode::stretching) ++broken_stretching_;
      broken_energy_ += r.energy;
      if (healing_) dormant_[r.beam] = 0;  // a candidate from now on
    }
}

}  // namespace fragkit::sim
