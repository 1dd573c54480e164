// Block evaluation of the contact loads (contact_block.hpp): gather four pairs into
// 4-lane vectors (simd4.hpp), the lines of pair_loads on them, touching and friction
// branches as selects. One out-of-line function: every block runs the same machine code.
#include "fragkit/sim/contact_block.hpp"

#include "simd4.hpp"

namespace fragkit::sim {

using namespace simd4;

namespace {

// the four rows v[i[0..3]] as three lane vectors
inline W3 gather3(const std::vector<V3>& v, const std::int32_t* idx) {
  W3 out;
#if defined(__AVX__)
  vd unused;
  transpose(load_row(v[idx[0]]), load_row(v[idx[1]]), load_row(v[idx[2]]), load_row(v[idx[3]]),
            out.x, out.y, out.z, unused);
#else
  for (int l = 0; l < 4; ++l)
    out.x[l] = v[idx[l]].x, out.y[l] = v[idx[l]].y, out.z[l] = v[idx[l]].z;
#endif
  return out;
}
inline vd gather1(const std::vector<double>& v, const std::int32_t* idx) {
  return vd{v[idx[0]], v[idx[1]], v[idx[2]], v[idx[3]]};
}

}  // namespace

namespace {

// the touching test of pair_loads, d^2 < (r_i + r_j)^2, shared by both kernels below so
// that they flag the same lanes
inline auto touch_test(const W3& r, const vd& rsum, vd& d2) {
  d2 = dot(r, r);
  return d2 < rsum * rsum;
}

}  // namespace

int pair_block_touching(const ParticleState& s, const std::int32_t* i, const std::int32_t* j) {
  const W3 r = gather3(s.x, j) - gather3(s.x, i);
  const vd rsum = gather1(s.radius, i) + gather1(s.radius, j);
  vd d2;
  const auto touching = touch_test(r, rsum, d2);
  int mask = 0;
  for (int l = 0; l < kPairLanes; ++l) mask |= touching[l] != 0 ? 1 << l : 0;
  return mask;
}

void pair_block_loads(const ParticleState& s, const ContactLaw& law, bool friction,
                      const std::int32_t* i, const std::int32_t* j, PairBlock& out) {
  static_assert(kPairLanes == 4, "simd4 vectors hold 4 lanes");
  const vd zero = {0.0, 0.0, 0.0, 0.0};
  const W3 r = gather3(s.x, j) - gather3(s.x, i);
  const vd ri = gather1(s.radius, i), rj = gather1(s.radius, j);
  const vd rsum = ri + rj;
  vd d2;
  const auto touching = touch_test(r, rsum, d2);
  const vd d = vsqrt(d2);
  const vd xi = touching ? rsum - d : zero;  // no NaN from the lanes that do not touch
  const W3 nrm = (1.0 / d) * r;
  const vd r_eff = ri * rj / rsum;
  const vd mi = gather1(s.mass, i), mj = gather1(s.mass, j);
  const vd m_eff = mi * mj / (mi + mj);
  vd fn = (4.0 / 3.0) * law.e_star_pair * vsqrt(r_eff * xi) * xi;  // hertz_force (contact.hpp)
  const W3 vrel = gather3(s.v, j) - gather3(s.v, i);
  const vd vn = dot(vrel, nrm);
  const double gamma_n = law.normal_damping;
  vd power = zero;
  if (gamma_n > 0.0) {
    fn -= gamma_n * m_eff * vn;
    power += gamma_n * m_eff * vn * vn;
  }
  W3 f_j = fn * nrm;
  W3 m_i{zero, zero, zero}, m_j{zero, zero, zero};
  if (friction) {
    const W3 wi = gather3(s.w, i), wj = gather3(s.w, j);
    const W3 vc = vrel + cross(wj, (-rj) * nrm) - cross(wi, ri * nrm);
    const W3 vt = vc - dot(vc, nrm) * nrm;
    const vd vt_abs = vsqrt(dot(vt, vt));
    const auto slip = vt_abs > 0.0;
    const vd afn = fn < 0.0 ? -fn : fn;
    const vd coulomb = law.friction * afn, viscous = law.tangential_damping * m_eff * vt_abs;
    const vd ft = viscous < coulomb ? viscous : coulomb;  // std::min(coulomb, viscous)
    const W3 ftj = ((-ft) / vt_abs) * vt;
    const W3 fj_slip = f_j + ftj;
    const W3 mj_slip = cross((-rj) * nrm, ftj);
    const W3 mi_slip = cross(ri * nrm, -ftj);
    const vd p_slip = power + ft * vt_abs;
    f_j = {slip ? fj_slip.x : f_j.x, slip ? fj_slip.y : f_j.y, slip ? fj_slip.z : f_j.z};
    m_j = {slip ? mj_slip.x : zero, slip ? mj_slip.y : zero, slip ? mj_slip.z : zero};
    m_i = {slip ? mi_slip.x : zero, slip ? mi_slip.y : zero, slip ? mi_slip.z : zero};
    power = slip ? p_slip : power;
  }
  for (int l = 0; l < kPairLanes; ++l) {
    out.fx[l] = f_j.x[l], out.fy[l] = f_j.y[l], out.fz[l] = f_j.z[l];
    out.mix[l] = m_i.x[l], out.miy[l] = m_i.y[l], out.miz[l] = m_i.z[l];
    out.mjx[l] = m_j.x[l], out.mjy[l] = m_j.y[l], out.mjz[l] = m_j.z[l];
    out.power[l] = power[l];
    out.touching[l] = touching[l] != 0;
  }
}

}  // namespace fragkit::sim
