// The beam loads of beam.hpp evaluated for a block of kBeamLanes beams at once: the two
// ends' positions, orientations, radii and rest frames are gathered into lane arrays and
// the formulas of beam_loads run lane by lane in one loop the compiler vectorises (one
// beam per SIMD lane with AVX2/AVX-512). Same formulas and operation order as beam_loads;
// results agree with it to rounding (FMA contraction may differ), and every beam gets the
// same bits whichever block and lane it is in (the engine relies on it: a beam crossing
// two thread ranges is evaluated by both owners).
#pragma once

#include <cstdint>

#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/state.hpp"

namespace fragkit::sim {

/// Beams per block (4 doubles = one AVX2 register).
inline constexpr int kBeamLanes = 4;

/// Loads of a block of beams, lane l = the l-th beam index given to beam_block_loads.
struct BeamBlock {
  double fx[kBeamLanes], fy[kBeamLanes], fz[kBeamLanes];     ///< force on particle j [N]
  double mix[kBeamLanes], miy[kBeamLanes], miz[kBeamLanes];  ///< torque on i, world frame [N m]
  double mjx[kBeamLanes], mjy[kBeamLanes], mjz[kBeamLanes];  ///< torque on j, world frame [N m]
  double strain[kBeamLanes];                                 ///< (l - l0)/l0 [1]
  double sin2_i[kBeamLanes], cos_i[kBeamLanes];  ///< bending angle Theta_i: sin^2, cos [1]
  double sin2_j[kBeamLanes], cos_j[kBeamLanes];  ///< bending angle Theta_j: sin^2, cos [1]
  double energy[kBeamLanes];                     ///< elastic energy U [J] (only when asked for)

  V3 f_j(int l) const { return {fx[l], fy[l], fz[l]}; }
  V3 m_i(int l) const { return {mix[l], miy[l], miz[l]}; }
  V3 m_j(int l) const { return {mjx[l], mjy[l], mjz[l]}; }
  /// Lane l as BeamLoads, e.g. for breaking_test.
  BeamLoads loads(int l) const {
    BeamLoads L;
    L.f_j = f_j(l);
    L.m_i = m_i(l);
    L.m_j = m_j(l);
    L.strain = strain[l];
    L.sin2_i = sin2_i[l];
    L.cos_i = cos_i[l];
    L.sin2_j = sin2_j[l];
    L.cos_j = cos_j[l];
    L.energy = energy[l];
    return L;
  }
};

/// Loads of the kBeamLanes beams k[0..kBeamLanes) (indices into b; repeat an index to pad
/// a short block) at the current state, as beam_loads<with_energy> gives them one at a
/// time (energy 0 unless with_energy).
void beam_block_loads(const BeamSet& b, const std::int32_t* k, const ParticleState& s,
                      BeamBlock& out, bool with_energy = false);

/// Lanes of blk that breaking_test (beam.hpp) might break with thresholds eps_th[l],
/// theta_th_rad[l]: bit l clear iff break_ruled_out (beam.hpp, breaking_test's cheap half)
/// holds for lane l, so only the set bits need breaking_test.
int beam_block_break_candidates(const BeamBlock& blk, const double* eps_th,
                                const double* theta_th_rad);

}  // namespace fragkit::sim
