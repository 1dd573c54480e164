// Block evaluation of the beam loads (beam_block.hpp): gather into 4-lane vectors
// (simd4.hpp), the lines of beam_loads (beam.hpp; formulas in its file comment) on them.
// One out-of-line function, so every block of every caller runs the same machine code.
#include "fragkit/sim/beam_block.hpp"

#include <numbers>

#include "simd4.hpp"

namespace fragkit::sim {

using namespace simd4;

namespace {

// The kernel for one beam law: kTimoshenko = false is the Euler-Bernoulli element with its
// constant moment coefficients 4 and 2; true computes them per lane from Phi (beam.hpp).
template <bool kTimoshenko>
[[gnu::always_inline]] inline void block_loads(const BeamSet& b, const std::int32_t* k,
                                               const ParticleState& s, BeamBlock& out,
                                               bool with_energy) {
  constexpr int W = kBeamLanes;
  // gather: bond vector, end orientations, rest frames, radii, rest length
  W3 r;
  WQ qi, qj, fi, fj;
  std::int32_t pi[W], pj[W];
  for (int l = 0; l < W; ++l) pi[l] = b.i[k[l]], pj[l] = b.j[k[l]];
  const vd l0 = {b.rest_length[k[0]], b.rest_length[k[1]], b.rest_length[k[2]],
                 b.rest_length[k[3]]};
  const vd ri = {s.radius[pi[0]], s.radius[pi[1]], s.radius[pi[2]], s.radius[pi[3]]};
  const vd rj = {s.radius[pj[0]], s.radius[pj[1]], s.radius[pj[2]], s.radius[pj[3]]};
#if defined(__AVX__)
  // four 4-double rows (one per beam) transposed into lanes in registers; a lane-by-lane
  // fill through memory would stall on store forwarding
  auto quats = [&](const Quat* q, const std::int32_t* idx, WQ& dst) {
    transpose(_mm256_loadu_pd(&q[idx[0]].w), _mm256_loadu_pd(&q[idx[1]].w),
              _mm256_loadu_pd(&q[idx[2]].w), _mm256_loadu_pd(&q[idx[3]].w), dst.w, dst.x, dst.y,
              dst.z);
  };
  quats(s.q.data(), pi, qi);
  quats(s.q.data(), pj, qj);
  const std::int32_t kk[W] = {k[0], k[1], k[2], k[3]};
  quats(b.frame_i.data(), kk, fi);
  quats(b.frame_j.data(), kk, fj);
  // x_j - x_i as (x, y, z, 0) rows
  __m256d d[W];
  for (int l = 0; l < W; ++l) d[l] = _mm256_sub_pd(load_row(s.x[pj[l]]), load_row(s.x[pi[l]]));
  vd unused;
  transpose(d[0], d[1], d[2], d[3], r.x, r.y, r.z, unused);
#else
  for (int l = 0; l < W; ++l) {
    const V3 dd = s.x[pj[l]] - s.x[pi[l]];
    r.x[l] = dd.x, r.y[l] = dd.y, r.z[l] = dd.z;
    const Quat a = s.q[pi[l]], c = s.q[pj[l]], e = b.frame_i[k[l]], g = b.frame_j[k[l]];
    qi.w[l] = a.w, qi.x[l] = a.x, qi.y[l] = a.y, qi.z[l] = a.z;
    qj.w[l] = c.w, qj.x[l] = c.x, qj.y[l] = c.y, qj.z[l] = c.z;
    fi.w[l] = e.w, fi.x[l] = e.x, fi.y[l] = e.y, fi.z[l] = e.z;
    fj.w[l] = g.w, fj.x[l] = g.x, fj.y[l] = g.y, fj.z[l] = g.z;
  }
#endif
  // beam_stiffness (beam.hpp): d = ratio (r_i + r_j), A = pi d^2/4, I = pi d^4/64, J = 2 I
  const BeamMaterial& mat = b.material;
  const vd dia = mat.diameter_ratio * (ri + rj);
  const vd d2 = dia * dia;
  const vd area = std::numbers::pi * d2 / 4.0;
  const vd second_moment = std::numbers::pi * d2 * d2 / 64.0;
  const vd inv_l0 = 1.0 / l0;
  const vd axial = mat.youngs_modulus * area * inv_l0;
  const vd bending = mat.youngs_modulus * second_moment * inv_l0;
  const vd twist_k = mat.shear_modulus * 2.0 * second_moment * inv_l0;
  // beam_loads (beam.hpp), line by line
  const vd l2 = dot(r, r);
  const vd inv_l = 1.0 / vsqrt(l2);
  const vd len = l2 * inv_l;
  const W3 rh = inv_l * r;
  W3 ti, tj, ai, aj;
  frame_axes(mul(qi, fi), ti, ai);
  frame_axes(mul(qj, fj), tj, aj);
  const W3 th_i = cross(rh, ti);
  const W3 th_j = cross(rh, tj);
  W3 gi, gj;
  vd ca, cb;  // moment coefficients a, b (beam.hpp BeamStiffness)
  if constexpr (kTimoshenko) {
    // Timoshenko element (Przemieniecki 1968): a = (4 + Phi)/(1 + Phi), b = (2 - Phi)/(1 + Phi),
    // Phi = 12 EI/(kappa G A l0^2) as timoshenko_phi (beam.hpp)
    const vd phi = (0.75 * mat.youngs_modulus / (mat.shear_coefficient * mat.shear_modulus)) * d2 *
                   inv_l0 * inv_l0;
    const vd inv = 1.0 / (1.0 + phi);
    ca = (4.0 + phi) * inv;
    cb = (2.0 - phi) * inv;
  } else {  // Euler-Bernoulli: the constants 4 and 2
    ca = vd{4.0, 4.0, 4.0, 4.0};
    cb = vd{2.0, 2.0, 2.0, 2.0};
  }
  gi = bending * (ca * th_i + cb * th_j);
  gj = bending * (cb * th_i + ca * th_j);
  const vd ci = dot(ti, rh), cj = dot(tj, rh);
  W3 m_i = dot(ti, gi) * rh - ci * gi;
  W3 m_j = dot(tj, gj) * rh - cj * gj;
  const W3 h = cross(ti, gi) + cross(tj, gj);
  const W3 ph = h - dot(h, rh) * rh;
  const vd dl = len - l0;
  const W3 f_j = (-axial * dl) * rh - inv_l * ph;
  // twist, its branch as a select: no torque where the projected references degenerate
  const vd alpha = dot(ai, rh), beta = dot(aj, rh);
  const vd npp2 = (1.0 - alpha * alpha) * (1.0 - beta * beta);
  const auto twist = npp2 > 1e-24;
  const vd one = {1.0, 1.0, 1.0, 1.0}, zero = {0.0, 0.0, 0.0, 0.0};
  const vd inv_npp = 1.0 / vsqrt(twist ? npp2 : one);
  const vd sin_phi = dot(rh, cross(ai, aj)) * inv_npp;
  const W3 mt = ((twist ? twist_k : zero) * sin_phi) * rh;
  m_i = m_i + mt;
  m_j = m_j - mt;
  const vd strain = dl * inv_l0, s2i = dot(th_i, th_i), s2j = dot(th_j, th_j);
  vd energy = zero;
  if (with_energy) {  // beam_loads<true>
    const vd cos_phi = twist ? (dot(ai, aj) - alpha * beta) * inv_npp : one;
    const vd ha = 0.5 * ca;
    energy = 0.5 * axial * dl * dl + bending * (ha * s2i + ha * s2j + cb * dot(th_i, th_j)) +
             twist_k * (1.0 - cos_phi);
  }
  for (int l = 0; l < W; ++l) {
    out.fx[l] = f_j.x[l], out.fy[l] = f_j.y[l], out.fz[l] = f_j.z[l];
    out.mix[l] = m_i.x[l], out.miy[l] = m_i.y[l], out.miz[l] = m_i.z[l];
    out.mjx[l] = m_j.x[l], out.mjy[l] = m_j.y[l], out.mjz[l] = m_j.z[l];
    out.strain[l] = strain[l];
    out.sin2_i[l] = s2i[l], out.cos_i[l] = ci[l];
    out.sin2_j[l] = s2j[l], out.cos_j[l] = cj[l];
    out.energy[l] = energy[l];
  }
}

}  // namespace

void beam_block_loads(const BeamSet& b, const std::int32_t* k, const ParticleState& s,
                      BeamBlock& out, bool with_energy) {
  if (b.material.law == BeamLaw::timoshenko) {
    block_loads<true>(b, k, s, out, with_energy);
  } else {
    block_loads<false>(b, k, s, out, with_energy);
  }
}

int beam_block_break_candidates(const BeamBlock& blk, const double* eps_th,
                                const double* theta_th_rad) {
  constexpr int W = kBeamLanes;
  vd strain, s2i, s2j, ci, cj, et, tt;
  for (int l = 0; l < W; ++l) {
    strain[l] = blk.strain[l], s2i[l] = blk.sin2_i[l], s2j[l] = blk.sin2_j[l];
    ci[l] = blk.cos_i[l], cj[l] = blk.cos_j[l], et[l] = eps_th[l], tt[l] = theta_th_rad[l];
  }
  vd strain_term;
  const auto safe = break_ruled_out(strain, s2i, s2j, ci, cj, et, tt, strain_term);  // beam.hpp
  int mask = 0;
  for (int l = 0; l < W; ++l) mask |= safe[l] == 0 ? 1 << l : 0;
  return mask;
}

}  // namespace fragkit::sim
