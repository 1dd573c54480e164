#include "fragkit/sim/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fragkit::sim {

namespace {

// Gershgorin rows of the intact beams (lt: translational, lr: rotational) [1/s^2]
void add_beam_rows(const ParticleState& s, const BeamSet& beams, const BeamMaterial& mat,
                   std::vector<double>& lt, std::vector<double>& lr) {
  for (std::size_t k = 0; k < beams.size(); ++k) {
    if (!beams.intact[k]) continue;
    const std::int32_t i = beams.i[k], j = beams.j[k];
    const double l0 = beams.rest_length[k];
    const BeamStiffness st = beam_stiffness(mat, s.radius[i], s.radius[j], l0);
    // a + b = 6/(1 + Phi): shear 12 EI/((1 + Phi) l0^3), coupling 6 EI/((1 + Phi) l0^2);
    // moments a EI/l0 and |b| EI/l0 (Euler-Bernoulli: 12, 6, 4, 2; beam.hpp BeamStiffness)
    const double sum_ab = st.bend_a + st.bend_b;
    const double ks = (2.0 * sum_ab) * st.bending / (l0 * l0);
    const double c = sum_ab * st.bending / l0;
    auto row = [&](std::int32_t a, std::int32_t b) {
      const double ma = s.mass[a], mb = s.mass[b], ja = s.inertia[a], jb = s.inertia[b];
      lt[a] += (st.axial + ks) / ma + (st.axial + ks) / std::sqrt(ma * mb) +
               c / std::sqrt(ma * ja) + c / std::sqrt(ma * jb);
      lr[a] += (st.bend_a * st.bending + st.twist) / ja +
               (std::abs(st.bend_b) * st.bending + st.twist) / std::sqrt(ja * jb) +
               c / std::sqrt(ja * ma) + c / std::sqrt(ja * mb);
    };
    row(i, j);
    row(j, i);
  }
}

StableStep from_rows(const std::vector<double>& lt, const std::vector<double>& lr) {
  const double max_t = lt.empty() ? 0.0 : *std::max_element(lt.begin(), lt.end());
  const double max_r = lr.empty() ? 0.0 : *std::max_element(lr.begin(), lr.end());
  const double inf = std::numeric_limits<double>::infinity();
  StableStep out;
  out.translational = max_t > 0 ? 2.0 / std::sqrt(max_t) : inf;
  out.rotational = max_r > 0 ? 2.0 / std::sqrt(max_r) : inf;
  out.bound = std::min(out.translational, out.rotational);
  return out;
}

}  // namespace

StableStep stable_time_step(const ParticleState& s, const BeamSet& beams, const BeamMaterial& mat,
                            const ContactLaw& law, double v_est) {
  const std::size_t n = s.size();
  std::vector<double> lt(n, 0.0), lr(n, 0.0);
  add_beam_rows(s, beams, mat, lt, lr);
  const double v = std::max(v_est, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = s.radius[i], m = s.mass[i];
    // wall: reduced mass m, radius r
    const double kw =
        hertz_stiffness(law.e_star_wall, r, hertz_max_overlap(law.e_star_wall, r, m, v));
    // a pair of equal particles: reduced mass m/2, radius r/2; up to 12 neighbours
    const double kp = hertz_stiffness(law.e_star_pair, 0.5 * r,
                                      hertz_max_overlap(law.e_star_pair, 0.5 * r, 0.5 * m, v));
    lt[i] += kw / m + 12.0 * 2.0 * kp / m;
  }
  return from_rows(lt, lr);
}

StableStep stable_time_step_now(const ParticleState& s, const BeamSet& beams,
                                const BeamMaterial& mat, const ContactLaw& law,
                                const std::vector<std::int32_t>& pair_i,
                                const std::vector<std::int32_t>& pair_j) {
  const std::size_t n = s.size();
  std::vector<double> lt(n, 0.0), lr(n, 0.0);
  add_beam_rows(s, beams, mat, lt, lr);
  for (std::size_t i = 0; i < n; ++i) {  // the wall at z = 0, Hertz at the overlap now
    const double xi = s.radius[i] - s.x[i].z;
    if (xi > 0.0) lt[i] += hertz_stiffness(law.e_star_wall, s.radius[i], xi) / s.mass[i];
  }
  for (std::size_t p = 0; p < pair_i.size(); ++p) {
    const std::int32_t i = pair_i[p], j = pair_j[p];
    const double rsum = s.radius[i] + s.radius[j];
    const double d2 = norm2(s.x[j] - s.x[i]);
    if (!(d2 < rsum * rsum)) continue;  // not touching: no sqrt for most listed pairs
    const double xi = rsum - std::sqrt(d2);
    const double k = hertz_stiffness(law.e_star_pair, s.radius[i] * s.radius[j] / rsum, xi);
    // Gershgorin row: diagonal k/m_a plus the off-diagonal k/sqrt(m_a m_b)
    const double off = k / std::sqrt(s.mass[i] * s.mass[j]);
    lt[i] += k / s.mass[i] + off;
    lt[j] += k / s.mass[j] + off;
  }
  return from_rows(lt, lr);
}

}  // namespace fragkit::sim
