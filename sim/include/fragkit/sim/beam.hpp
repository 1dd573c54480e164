// Elastic beams between bonded particles: the corotational Euler-Bernoulli element of
// docs/model.md §2 (stretching, shear and bending in two planes, torsion) written as the exact
// gradient of a rotation-invariant potential, and the breaking rule of paper Eq. (1).
//
// Per beam we store the rest length l0 and, per end, the beam's rest frame in that body's
// frame as a unit quaternion c_k (its first axis the bond direction at insertion d_k, its
// second a transverse reference u_k for twist): R_k d_k and R_k u_k are the first two
// columns of R(q_k c_k). Stiffnesses are recomputed from the radii (beam_stiffness), so a
// beam costs 81 bytes. With t_k = R_k d_k, r^ = (x_j - x_i)/l and theta_k = r^ x t_k (|theta_k| =
// sin Theta_k):
//   U = EA/(2 l0) dl^2 + (EI/l0)(a/2 theta_i^2 + a/2 theta_j^2 + b theta_i.theta_j)
//       + (GJ/l0)(1 - cos phi)
// with a = 4, b = 2 (Euler-Bernoulli) or, for the Timoshenko law, a = (4 + Phi)/(1 + Phi),
// b = (2 - Phi)/(1 + Phi), Phi = 12EI/(kappa G A l0^2) (BeamStiffness, timoshenko_phi).
// For small rotations and Euler-Bernoulli the loads are exactly those of docs/model.md §2:
//   F_j = -(EA dl/l0) r^ + (6EI/l^2)(theta_i + theta_j) x r^,  M_i = -(EI/l)(4theta_i + 2theta_j) +
//   ...
// (the moments use l0, the shear 1/(l l0); they differ from its l only at second order).
// Large rotations soften as sin Theta, which keeps a potential and exact momentum balance.
// Twist phi is the signed angle about r^ between the projected references; its torque is a
// pure couple (exact balance), its coupling to bending is neglected (third order).
#pragma once

#include <cstdint>
#include <numbers>
#include <vector>

#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/state.hpp"
#include "fragkit/sim/vector3.hpp"

namespace fragkit::sim {

/// Beam theory of the bending and shear part: Euler-Bernoulli (shear-rigid) or Timoshenko
/// (shear-flexible, Phi = 12 EI/(kappa G A l0^2)).
enum class BeamLaw : std::uint8_t { euler_bernoulli, timoshenko };

/// Material of the beams: moduli, the beam diameter rule and the beam law.
struct BeamMaterial {
  double youngs_modulus = 1.3e9;  ///< E_b [Pa]
  double shear_modulus = 0.5e9;   ///< G_b [Pa] (torsion; with Timoshenko also transverse shear)
  double diameter_ratio = 1.0;    ///< beam diameter / mean particle diameter [1]
  BeamLaw law = BeamLaw::euler_bernoulli;
  double shear_coefficient = 0.9;  ///< Timoshenko shear coefficient kappa [1] (Timoshenko only)
};

/// Stiffnesses of one beam: EA/l0 [N/m], EI/l0 [N m], GJ/l0 [N m], and the end-moment
/// coefficients a, b of M_i = -(EI/l0)(a theta_i + b theta_j): Euler-Bernoulli 4 and 2,
/// Timoshenko (4 + Phi)/(1 + Phi) and (2 - Phi)/(1 + Phi) (shear 6EI/((1 + Phi) l^2)).
struct BeamStiffness {
  double axial, bending, twist;
  double bend_a = 4.0, bend_b = 2.0;
};

/// Shear-flexibility factor of a Timoshenko beam of diameter d (d2 = d^2) and rest length l0:
/// Phi = 12 EI/(kappa G A l0^2) = (3/4) (E/(kappa G)) (d/l0)^2 for a circular section
/// (standard Timoshenko beam element, Przemieniecki, Theory of Matrix Structural Analysis, 1968).
inline double timoshenko_phi(const BeamMaterial& mat, double d2, double inv_l0) {
  return 0.75 * mat.youngs_modulus / (mat.shear_coefficient * mat.shear_modulus) * d2 * inv_l0 *
         inv_l0;
}
/// Section properties of a circular beam of diameter d = ratio (r_i + r_j): A = pi d^2/4,
/// I = pi d^4/64, J = pi d^4/32 (docs/model.md §2), divided by the rest length l0 [m].
inline BeamStiffness beam_stiffness(const BeamMaterial& mat, double r_i, double r_j, double l0) {
  const double d = mat.diameter_ratio * (r_i + r_j);
  const double d2 = d * d;
  const double area = std::numbers::pi * d2 / 4.0;
  const double second_moment = std::numbers::pi * d2 * d2 / 64.0;
  const double inv_l0 = 1.0 / l0;  // one division (the block kernel's too)
  BeamStiffness st{mat.youngs_modulus * area * inv_l0, mat.youngs_modulus * second_moment * inv_l0,
                   mat.shear_modulus * 2.0 * second_moment * inv_l0};
  if (mat.law == BeamLaw::timoshenko) {
    // end moments (4 + Phi)/(1 + Phi), (2 - Phi)/(1 + Phi) (Przemieniecki 1968, Timoshenko element)
    const double phi = timoshenko_phi(mat, d2, inv_l0);
    const double inv = 1.0 / (1.0 + phi);
    st.bend_a = (4.0 + phi) * inv;
    st.bend_b = (2.0 - phi) * inv;
  }
  return st;
}

/// Beams in structure-of-arrays form (81 bytes a beam without healing or disorder). Columns marked
/// (healing) are empty unless healing is on; per-beam thresholds are empty unless Weibull disorder
/// is on.
struct BeamSet {
  std::vector<std::int32_t> i, j;   ///< particle indices (i < j)
  std::vector<double> rest_length;  ///< l0 [m]
  /// Rest frame of the beam in the body frames of i and j [1]: axis 1 = bond direction
  /// i->j at insertion, axis 2 = transverse twist reference (frame_axes gives both).
  std::vector<Quat> frame_i, frame_j;
  BeamMaterial material;                  ///< of every beam (set by add and reset_undeformed)
  std::vector<std::uint8_t> intact;       ///< 1 carries load, 0 broken
  std::vector<double> threshold_strain;   ///< per-beam eps_th [1] (disorder only)
  std::vector<double> threshold_bending;  ///< per-beam Theta_th [rad] (disorder only)
  std::vector<std::int64_t> broken_step;  ///< step of the last break, -1 never (healing)
  /// time the pair has been pressed without a beam [s] (healing)
  std::vector<double> pressed_time;
  std::vector<std::int32_t> heal_count;  ///< heals of this pair (healing)

  std::size_t size() const { return i.size(); }
  /// Reserves room for n beams in every column in use.
  void reserve(std::size_t n, bool healing_columns);
  /// Appends an intact, undeformed beam between particles a and b for their current
  /// positions and orientations (rest length = distance, rest directions = current axis).
  void add(const ParticleState& s, const BeamMaterial& mat, std::int32_t a, std::int32_t b,
           bool healing_columns);
  /// Resets beam k to intact and undeformed at the current geometry (healing).
  void reset_undeformed(const ParticleState& s, const BeamMaterial& mat, std::size_t k);
};

/// Loads and deformation of one beam.
struct BeamLoads {
  V3 f_j;         ///< force on particle j [N] (particle i gets -f_j)
  V3 m_i, m_j;    ///< torques on i and j, world frame [N m]
  double strain;  ///< eps = (l - l0)/l0, signed [1]
  double sin2_i, cos_i, sin2_j,
      cos_j;      ///< sin^2 and cos of the bending angles Theta_i, Theta_j [1]
  double energy;  ///< elastic energy U [J] (only when asked for)
};

/// Evaluates beam k at the current state (see the file comment for the formulas); uses
/// positions, orientations q and radii of its two particles and b.material. The engine's
/// force loop runs beam_block_loads (beam_block.hpp, four beams a vector); this is its
/// scalar reference.
template <bool kEnergy>
[[gnu::always_inline]] inline BeamLoads beam_loads(const BeamSet& b, std::size_t k,
                                                   const ParticleState& s) {
  const std::int32_t i = b.i[k], j = b.j[k];
  const double l0 = b.rest_length[k];
  const BeamStiffness st = beam_stiffness(b.material, s.radius[i], s.radius[j], l0);
  const V3 r = s.x[j] - s.x[i];
  const double l2 = norm2(r);
  const double inv_l = 1.0 / std::sqrt(l2);
  const double l = l2 * inv_l;
  const V3 rh = inv_l * r;
  V3 ti, tj, ai, aj;  // end tangents R_k d_k and twist references R_k u_k (world frame)
  frame_axes(mul(s.q[i], b.frame_i[k]), ti, ai);
  frame_axes(mul(s.q[j], b.frame_j[k]), tj, aj);
  const V3 th_i = cross(rh, ti);
  const V3 th_j = cross(rh, tj);
  // g_k = dU/dtheta_k (Euler-Bernoulli: a = 4, b = 2)
  const double a = st.bend_a, bb = st.bend_b;
  const V3 gi = st.bending * (a * th_i + bb * th_j);
  const V3 gj = st.bending * (bb * th_i + a * th_j);
  BeamLoads out;
  // M_k = -t_k x (g_k x r^) = (t_k.g_k) r^ - (t_k.r^) g_k, from dU/dt_k = g_k x r^
  const double ci = dot(ti, rh), cj = dot(tj, rh);
  out.m_i = dot(ti, gi) * rh - ci * gi;
  out.m_j = dot(tj, gj) * rh - cj * gj;
  // dU/dr^ = sum t_k x g_k, projected normal to r^, divided by l
  const V3 h = cross(ti, gi) + cross(tj, gj);
  const V3 ph = h - dot(h, rh) * rh;
  const double dl = l - l0;
  out.f_j = (-st.axial * dl) * rh - inv_l * ph;
  // twist: signed angle about r^ between the projected transverse references
  // (projections p = a - (a.r^) r^ need not be formed: r^.(p_i x p_j) = r^.(a_i x a_j),
  // p_i.p_j = a_i.a_j - alpha beta, |p|^2 = 1 - alpha^2 for unit a)
  const double alpha = dot(ai, rh), beta = dot(aj, rh);
  const double npp2 = (1.0 - alpha * alpha) * (1.0 - beta * beta);
  double cos_phi = 1.0;
  if (npp2 > 1e-24) {
    const double inv_npp = 1.0 / std::sqrt(npp2);
    const double sin_phi = dot(rh, cross(ai, aj)) * inv_npp;
    cos_phi = (dot(ai, aj) - alpha * beta) * inv_npp;
    const V3 mt = (st.twist * sin_phi) * rh;
    out.m_i += mt;
    out.m_j -= mt;
  }
  out.strain = dl * (1.0 / l0);
  out.sin2_i = norm2(th_i);
  out.cos_i = ci;
  out.sin2_j = norm2(th_j);
  out.cos_j = cj;
  if constexpr (kEnergy) {
    const double ha = 0.5 * a;
    out.energy = 0.5 * st.axial * dl * dl +
                 st.bending * (ha * norm2(th_i) + ha * norm2(th_j) + bb * dot(th_i, th_j)) +
                 st.twist * (1.0 - cos_phi);
  } else {
    out.energy = 0.0;
  }
  return out;
}

/// Outcome of the breaking test.
enum class BreakMode : std::int8_t { none = -1, stretching = 0, bending = 1 };

/// The cheap half of breaking_test, written once for a beam (T = double) and for the
/// block kernel's lanes (T = 4-lane vector, beam_block_break_candidates): sets the strain
/// term eps|eps|/eps_th^2 and returns true (a set lane) where a break is ruled out without
/// atan2: Theta_crit = Theta_th (1 - strain term) > pi, or Theta_crit > 0, both cos > 0
/// and max sin^2 < (2 Theta_crit / pi)^2 (from Theta <= (pi/2) sin Theta for cos > 0).
template <class T>
inline auto break_ruled_out(const T& strain, const T& sin2_i, const T& sin2_j, const T& cos_i,
                            const T& cos_j, const T& eps_th, const T& theta_th_rad,
                            T& strain_term) {
  const T abs_strain = strain < 0.0 ? -strain : strain;
  strain_term = strain * abs_strain / (eps_th * eps_th);
  const T theta_crit = theta_th_rad * (1.0 - strain_term);  // break iff Theta >= theta_crit
  const T s2max = sin2_i > sin2_j ? sin2_i : sin2_j;
  const T cmin = cos_i < cos_j ? cos_i : cos_j;
  const T lim = theta_crit * (2.0 / std::numbers::pi);
  return (theta_crit > std::numbers::pi) |
         ((theta_crit > 0.0) & (cmin > 0.0) & (s2max < lim * lim));
}

/// Breaking rule, paper Eq. (1): eps|eps|/eps_th^2 + max(Theta_i, Theta_j)/Theta_th >= 1,
/// Theta = atan2(sin, cos) in [0, pi]. Mode is the larger of the two terms. atan2 is only
/// evaluated when break_ruled_out cannot rule a break out.
inline BreakMode breaking_test(const BeamLoads& L, double eps_th, double theta_th_rad) {
  double strain_term;
  if (break_ruled_out(L.strain, L.sin2_i, L.sin2_j, L.cos_i, L.cos_j, eps_th, theta_th_rad,
                      strain_term))
    return BreakMode::none;
  const double theta =
      std::max(std::atan2(std::sqrt(L.sin2_i), L.cos_i), std::atan2(std::sqrt(L.sin2_j), L.cos_j));
  const double bend_term = theta / theta_th_rad;
  if (strain_term + bend_term < 1.0) return BreakMode::none;
  return strain_term >= bend_term ? BreakMode::stretching : BreakMode::bending;
}

/// Draws per-beam thresholds from Weibull distributions with shape k and scales eps_th,
/// Theta_th (x = x0 (-ln(1-u))^(1/k)), from a seeded mt19937_64 (portable across libraries).
void draw_weibull_thresholds(BeamSet& beams, double eps_th, double theta_th_rad, double shape,
                             std::uint64_t seed);

}  // namespace fragkit::sim
