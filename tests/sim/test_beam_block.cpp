// Block beam kernel (beam_block.hpp) against the scalar reference beam_loads (beam.hpp):
// the same loads to rounding on random beams (large rotations, stretch and compression,
// twist references near the bond axis), the same break decisions, and lane independence.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/beam_block.hpp"
#include "fragkit/sim/state.hpp"

using namespace fragkit::sim;

namespace {

constexpr double kR = 1e-4;  // particle radius [m]

Quat random_unit_quat(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return normalized(Quat{g(rng), g(rng), g(rng), g(rng)});
}

// |a - b| relative to the scale of the quantity (the larger norm, or `floor` when both vanish)
double rel(V3 a, V3 b, double floor) { return norm(a - b) / std::max({norm(a), norm(b), floor}); }

struct Beams {
  ParticleState s;
  BeamSet b;
};

// n beams between particle pairs at about 2 r, then each end turned by a random rotation
// of up to `max_angle` [rad] and the pair stretched or compressed by up to 5 %.
Beams random_beams(int n, double max_angle, std::uint64_t seed, const BeamMaterial& mat = {}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Beams out;
  for (int k = 0; k < n; ++k) {
    const V3 xi{u(rng) * 1e-3, u(rng) * 1e-3, u(rng) * 1e-3};
    V3 d{u(rng), u(rng), u(rng)};
    d = ((2.0 + 0.2 * u(rng)) * kR / norm(d)) * d;
    out.s.add(xi, kR * (1.0 + 0.3 * u(rng)), 2500.0);
    out.s.add(xi + d, kR * (1.0 + 0.3 * u(rng)), 2500.0);
    const std::int32_t a = 2 * k, c = 2 * k + 1;
    out.s.q[a] = random_unit_quat(rng);  // arbitrary rest orientations
    out.s.q[c] = random_unit_quat(rng);
    out.b.add(out.s, mat, a, c, false);
  }
  for (int k = 0; k < n; ++k) {
    const std::int32_t a = 2 * k, c = 2 * k + 1;
    for (const std::int32_t p : {a, c}) {
      V3 axis{u(rng), u(rng), u(rng)};
      axis = (max_angle * std::abs(u(rng)) / norm(axis)) * axis;
      out.s.q[p] = normalized(mul(quat_from_rotation_vector(axis), out.s.q[p]));
    }
    out.s.x[c] = out.s.x[a] + (1.0 + 0.05 * u(rng)) * (out.s.x[c] - out.s.x[a]);
  }
  return out;
}

// max relative difference of the block loads from beam_loads over all beams, blocks of
// consecutive beams (the last one padded by repeating its first beam)
double max_rel_difference(const Beams& bs, int* mode_mismatches) {
  const BeamSet& b = bs.b;
  const int n = static_cast<int>(b.size());
  double worst = 0.0;
  for (int k0 = 0; k0 < n; k0 += kBeamLanes) {
    std::int32_t idx[kBeamLanes];
    for (int l = 0; l < kBeamLanes; ++l) idx[l] = k0 + l < n ? k0 + l : k0;
    BeamBlock blk;
    beam_block_loads(b, idx, bs.s, blk);
    for (int l = 0; l < kBeamLanes; ++l) {
      const BeamLoads ref = beam_loads<false>(b, idx[l], bs.s);
      const BeamLoads got = blk.loads(l);
      const std::int32_t i = b.i[idx[l]], j = b.j[idx[l]];
      const BeamStiffness st =
          beam_stiffness(b.material, bs.s.radius[i], bs.s.radius[j], b.rest_length[idx[l]]);
      // floors: the load scales of the beam (force EA/l0 x 1e-12 m, torque GJ/l0 x 1e-12 rad)
      worst = std::max(worst, rel(got.f_j, ref.f_j, st.axial * 1e-12));
      worst = std::max(worst, rel(got.m_i, ref.m_i, st.twist * 1e-12));
      worst = std::max(worst, rel(got.m_j, ref.m_j, st.twist * 1e-12));
      worst = std::max(worst,
                       std::abs(got.strain - ref.strain) / std::max(std::abs(ref.strain), 1e-12));
      worst = std::max(worst, std::abs(got.sin2_i - ref.sin2_i) / std::max(ref.sin2_i, 1e-24));
      worst = std::max(worst, std::abs(got.sin2_j - ref.sin2_j) / std::max(ref.sin2_j, 1e-24));
      worst = std::max(worst, std::abs(got.cos_i - ref.cos_i));
      worst = std::max(worst, std::abs(got.cos_j - ref.cos_j));
      if (mode_mismatches && breaking_test(got, 0.02, 0.3) != breaking_test(ref, 0.02, 0.3))
        ++*mode_mismatches;
    }
  }
  return worst;
}

}  // namespace

TEST_CASE(
    "Beam block: loads equal beam_loads to rounding on random beams, small and large rotations",
    "[sim][beam]") {
  const double max_angle = GENERATE(1e-6, 0.05, 0.5, 3.0);  // [rad]
  const Beams bs = random_beams(203, max_angle, 11);        // 203: the last block is padded
  int mismatches = 0;
  INFO("max rotation " << max_angle << " rad");
  CHECK(max_rel_difference(bs, &mismatches) < 1e-14);
  CHECK(mismatches == 0);
}

TEST_CASE(
    "Beam block: Timoshenko loads and energy equal beam_loads to rounding, small and large Phi",
    "[sim][beam][timoshenko]") {
  BeamMaterial mat;
  mat.law = BeamLaw::timoshenko;
  mat.shear_coefficient = GENERATE(10.0, 0.9, 0.05);  // Phi about 0.2, 2, 40
  const double max_angle = GENERATE(0.05, 3.0);
  const Beams bs = random_beams(203, max_angle, 13, mat);
  int mismatches = 0;
  INFO("kappa " << mat.shear_coefficient << ", max rotation " << max_angle << " rad");
  CHECK(max_rel_difference(bs, &mismatches) < 1e-14);
  CHECK(mismatches == 0);
  double worst = 0.0;
  for (int k0 = 0; k0 < 200; k0 += kBeamLanes) {
    const std::int32_t idx[kBeamLanes] = {k0, k0 + 1, k0 + 2, k0 + 3};
    BeamBlock blk;
    beam_block_loads(bs.b, idx, bs.s, blk, true);
    for (int l = 0; l < kBeamLanes; ++l) {
      const double ref = beam_loads<true>(bs.b, idx[l], bs.s).energy;
      worst = std::max(worst, std::abs(blk.energy[l] - ref) / ref);
    }
  }
  CHECK(worst < 1e-11);  // as Euler-Bernoulli's below
}

TEST_CASE("Beam block: twist reference along the bond axis (degenerate and near it) as beam_loads",
          "[sim][beam]") {
  // Turn end i so its twist reference a_i = R_i u_i points along the bond, exactly and
  // within 1e-4 and 1e-7 rad: the projected reference vanishes or nearly does.
  for (const double tilt : {0.0, 1e-7, 1e-4}) {
    Beams bs = random_beams(8, 0.0, 5);
    for (std::size_t k = 0; k < bs.b.size(); ++k) {
      const std::int32_t i = bs.b.i[k], j = bs.b.j[k];
      V3 t, a;
      frame_axes(mul(bs.s.q[i], bs.b.frame_i[k]), t, a);
      const V3 rh = (1.0 / norm(bs.s.x[j] - bs.s.x[i])) * (bs.s.x[j] - bs.s.x[i]);
      // rotation taking a onto rh (axis a x rh), less `tilt`
      const V3 ax = cross(a, rh);
      const double angle = std::atan2(norm(ax), dot(a, rh)) - tilt;
      bs.s.q[i] = normalized(mul(quat_from_rotation_vector((angle / norm(ax)) * ax), bs.s.q[i]));
    }
    INFO("tilt " << tilt << " rad");
    // the twist torque's sensitivity grows as 1/|p| ~ 1/tilt: compare to the torque scale GJ/l0
    const double worst = max_rel_difference(bs, nullptr);
    CHECK(worst < (tilt > 0.0 ? 1e-14 / tilt : 1e-14));
  }
}

TEST_CASE("Beam block: a lane's loads do not depend on the other lanes (bit for bit)",
          "[sim][beam]") {
  const Beams bs = random_beams(12, 1.0, 3);
  const std::int32_t first[kBeamLanes] = {0, 1, 2, 3};
  const std::int32_t other[kBeamLanes] = {7, 9, 0, 11};
  BeamBlock a, c;
  beam_block_loads(bs.b, first, bs.s, a);
  beam_block_loads(bs.b, other, bs.s, c);
  CHECK(a.fx[0] == c.fx[2]);
  CHECK(a.fy[0] == c.fy[2]);
  CHECK(a.fz[0] == c.fz[2]);
  CHECK(a.mix[0] == c.mix[2]);
  CHECK(a.mjz[0] == c.mjz[2]);
  CHECK(a.strain[0] == c.strain[2]);
  CHECK(a.sin2_i[0] == c.sin2_i[2]);
  CHECK(a.cos_j[0] == c.cos_j[2]);
}

TEST_CASE(
    "Beam block: the break pre-filter keeps every beam breaking_test breaks, and rejects most "
    "intact ones",
    "[sim][beam]") {
  // thresholds per lane as with Weibull disorder: eps_th 0.005 ... 0.05, Theta_th 0.2 ... 200 deg
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int breaking = 0, candidates = 0, total = 0;
  for (const double max_angle : {0.003, 0.03, 0.3, 3.0}) {
    const Beams bs = random_beams(1001, max_angle, 11);
    const int n = static_cast<int>(bs.b.size());
    for (int k0 = 0; k0 < n; k0 += kBeamLanes) {
      std::int32_t idx[kBeamLanes];
      double et[kBeamLanes], tt[kBeamLanes];
      for (int l = 0; l < kBeamLanes; ++l) {
        idx[l] = k0 + l < n ? k0 + l : k0;
        et[l] = 0.005 * std::pow(10.0, u(rng));
        tt[l] = 0.2 * std::pow(1000.0, u(rng)) * std::numbers::pi / 180.0;
      }
      BeamBlock blk;
      beam_block_loads(bs.b, idx, bs.s, blk);
      const int mask = beam_block_break_candidates(blk, et, tt);
      for (int l = 0; l < kBeamLanes; ++l) {
        const bool breaks = breaking_test(blk.loads(l), et[l], tt[l]) != BreakMode::none;
        const bool candidate = (mask >> l & 1) != 0;
        INFO("max angle " << max_angle << " rad, beam " << idx[l]);
        if (breaks) CHECK(candidate);  // the filter never drops a break
        breaking += breaks;
        candidates += candidate;
        ++total;
      }
    }
  }
  INFO(breaking << " breaking, " << candidates << " candidates of " << total);
  CHECK(breaking > 200);
  CHECK(total - breaking > 1000);
  // the filter does its job: fewer than a quarter of the beams that hold reach breaking_test
  CHECK(candidates - breaking < (total - breaking) / 4);
}

TEST_CASE(
    "Beam block: the elastic energy equals beam_loads<true> to rounding, and is 0 unless asked for",
    "[sim][beam]") {
  for (const double max_angle : {0.0, 0.01, 1.0}) {
    const Beams bs = random_beams(203, max_angle, 21);
    const int n = static_cast<int>(bs.b.size());
    double worst = 0.0;
    for (int k0 = 0; k0 < n; k0 += kBeamLanes) {
      std::int32_t idx[kBeamLanes];
      for (int l = 0; l < kBeamLanes; ++l) idx[l] = k0 + l < n ? k0 + l : k0;
      BeamBlock with, without;
      beam_block_loads(bs.b, idx, bs.s, with, true);
      beam_block_loads(bs.b, idx, bs.s, without);
      for (int l = 0; l < kBeamLanes; ++l) {
        const double ref = beam_loads<true>(bs.b, idx[l], bs.s).energy;
        REQUIRE(ref > 0.0);
        // floor: the rounding of the terms' inputs, dl = l - l0 and 1 - cos phi cancel (a
        // few ulp of l0 and of 1, times EA dl and GJ/l0 [J])
        const std::int32_t i = bs.b.i[idx[l]], j = bs.b.j[idx[l]];
        const double l0 = bs.b.rest_length[idx[l]];
        const BeamStiffness st = beam_stiffness(bs.b.material, bs.s.radius[i], bs.s.radius[j], l0);
        const double dl = norm(bs.s.x[j] - bs.s.x[i]) - l0;
        const double floor = 1e3 * 1.1e-16 * (st.axial * l0 * std::abs(dl) + st.twist + st.bending);
        worst = std::max(worst, std::abs(with.energy[l] - ref) / (ref + floor));
        CHECK(without.energy[l] == 0.0);
      }
    }
    // 1e-11: the bending angles are cross products of nearly parallel unit vectors
    // (|theta| ~ 1e-3 here), so U ~ theta^2 carries ~1e-16/|theta| relative rounding per
    // operation (measured worst: 3e-12 at 0.01 rad)
    INFO("max angle " << max_angle << " rad, worst relative difference " << std::scientific
                      << worst);
    CHECK(worst < 1e-11);
  }
}
