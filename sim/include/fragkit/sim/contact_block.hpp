// Loads of particle-particle contacts (contact.hpp: Hertz + normal damping + Coulomb
// friction): pair_loads, the scalar reference for one pair, and pair_block_loads for
// kPairLanes pairs at once (one pair per SIMD lane; lanes that do not touch are computed
// and flagged, not branched over). Same formulas and operation order in both; every pair
// gets the same bits whichever block and lane it is in.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "fragkit/sim/contact.hpp"
#include "fragkit/sim/state.hpp"
#include "fragkit/sim/vector3.hpp"

namespace fragkit::sim {

/// Loads of one contact pair.
struct PairLoads {
  V3 f_j, m_i, m_j;    ///< force on j (i gets -f_j) [N], torques on i and j [N m]
  double power = 0.0;  ///< power dissipated by damping and friction [W]
  bool touching = false;
};

/// Loads of the pair (i, j) at the current state: Hertz F_n = (4/3) E* sqrt(R xi) xi
/// (Johnson §4), damping -gamma_n m_eff v_n, friction -min(mu |F_n|, gamma_t m_eff |v_t|) v_t^.
inline PairLoads pair_loads(const ParticleState& s, const ContactLaw& law, bool friction,
                            std::int32_t i, std::int32_t j) {
  PairLoads out;
  const V3 r = s.x[j] - s.x[i];
  const double rsum = s.radius[i] + s.radius[j];
  const double d2 = norm2(r);
  if (d2 >= rsum * rsum) return out;
  out.touching = true;
  const double d = std::sqrt(d2);
  const double xi = rsum - d;
  const V3 nrm = (1.0 / d) * r;
  const double r_eff = s.radius[i] * s.radius[j] / rsum;
  const double m_eff = s.mass[i] * s.mass[j] / (s.mass[i] + s.mass[j]);
  double fn = hertz_force(law.e_star_pair, r_eff, xi);
  const V3 vrel = s.v[j] - s.v[i];
  const double vn = dot(vrel, nrm);
  const double gamma_n = law.normal_damping;
  if (gamma_n > 0.0) {
    fn -= gamma_n * m_eff * vn;
    out.power += gamma_n * m_eff * vn * vn;
  }
  out.f_j = fn * nrm;
  if (friction) {
    // relative velocity of the contact point, tangential part
    const V3 vc = vrel + cross(s.w[j], (-s.radius[j]) * nrm) - cross(s.w[i], s.radius[i] * nrm);
    const V3 vt = vc - dot(vc, nrm) * nrm;
    const double vt_abs = norm(vt);
    if (vt_abs > 0.0) {
      const double ft =
          std::min(law.friction * std::abs(fn), law.tangential_damping * m_eff * vt_abs);
      const V3 ftj = (-ft / vt_abs) * vt;
      out.f_j += ftj;
      out.m_j = cross((-s.radius[j]) * nrm, ftj);
      out.m_i = cross(s.radius[i] * nrm, -ftj);
      out.power += ft * vt_abs;
    }
  }
  return out;
}

/// Pairs per block (4 doubles = one AVX2 register).
inline constexpr int kPairLanes = 4;

/// Loads of a block of pairs, lane l = pair (i[l], j[l]) given to pair_block_loads;
/// lanes with touching[l] == false carry no load (their other fields are meaningless).
struct PairBlock {
  double fx[kPairLanes], fy[kPairLanes], fz[kPairLanes];     ///< force on j [N]
  double mix[kPairLanes], miy[kPairLanes], miz[kPairLanes];  ///< torque on i [N m]
  double mjx[kPairLanes], mjy[kPairLanes], mjz[kPairLanes];  ///< torque on j [N m]
  double power[kPairLanes];                                  ///< dissipated power [W]
  bool touching[kPairLanes];

  V3 f_j(int l) const { return {fx[l], fy[l], fz[l]}; }
  V3 m_i(int l) const { return {mix[l], miy[l], miz[l]}; }
  V3 m_j(int l) const { return {mjx[l], mjy[l], mjz[l]}; }
};

/// Which of the kPairLanes pairs (i[l], j[l]) touch: bit l set iff pair_block_loads would
/// flag lane l touching. A cheap pre-filter (positions and radii only): in a bonded packing
/// most listed pairs are near neighbours across a gap.
int pair_block_touching(const ParticleState& s, const std::int32_t* i, const std::int32_t* j);

/// Loads of the kPairLanes pairs (i[l], j[l]) as pair_loads gives them one at a time
/// (repeat a pair to pad a short block).
void pair_block_loads(const ParticleState& s, const ContactLaw& law, bool friction,
                      const std::int32_t* i, const std::int32_t* j, PairBlock& out);

}  // namespace fragkit::sim
