// The two integrators: velocity Verlet with an exact-exponential quaternion update, and
// the 6-value (5th-order) Gear predictor-corrector (dem-physics notes §3).
#include <omp.h>

#include <cmath>

#include "fragkit/sim/engine.hpp"

namespace fragkit::sim {
namespace {

inline bool finite3(V3 a) { return std::isfinite(a.x + a.y + a.z); }

}  // namespace

void Engine::step() {
  last_breaks_.clear();
  last_heals_.clear();
  ++step_;
  time_ += dt_;
  if (gear_)
    step_gear();
  else
    step_verlet();
}

void Engine::step_verlet() {
  const std::int64_t n = static_cast<std::int64_t>(s_.size());
  const double dt = dt_, h = 0.5 * dt_;
  ParticleState& s = s_;
  // half kick + drift; spheres: q(t+dt) = exp(dt w) q(t) with w in the world frame
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    s.v[i] += (h * s.inv_mass[i]) * s.f[i];
    s.x[i] += dt * s.v[i];
    s.w[i] += (h * s.inv_inertia[i]) * s.m[i];
    s.q[i] = normalized(mul(quat_from_rotation_vector(dt * s.w[i]), s.q[i]));
  }
  heal();
  compute_forces();
  if (any_touching_) discover_touching_pairs();
  bool bad = false;
#pragma omp parallel for num_threads(threads_) schedule(static) reduction(|| : bad)
  for (std::int64_t i = 0; i < n; ++i) {
    s.v[i] += (h * s.inv_mass[i]) * s.f[i];
    s.w[i] += (h * s.inv_inertia[i]) * s.m[i];
    bad = bad || !finite3(s.x[i]) || !finite3(s.v[i]) || !finite3(s.w[i]);
  }
  check_finite(bad);
  remove_broken_loads();
}

void Engine::gear_init() {
  const std::size_t n = s_.size();
  // the first scaled derivatives dt v, dt w are not stored: v and w hold them
  g_[0] = {};
  h_[0] = {};
  for (int k = 1; k < 5; ++k) {
    g_[k].assign(n, V3{});
    h_[k].assign(n, V3{});
  }
  const double c2 = 0.5 * dt_ * dt_;
  for (std::size_t i = 0; i < n; ++i) {
    g_[1][i] = (c2 * s_.inv_mass[i]) * s_.f[i];
    h_[1][i] = (c2 * s_.inv_inertia[i]) * s_.m[i];
  }
}

void Engine::step_gear() {
  const std::int64_t n = static_cast<std::int64_t>(s_.size());
  const double inv_dt = 1.0 / dt_, c2 = 0.5 * dt_ * dt_;
  // Gear corrector coefficients for second-order equations, 6 values (Allen-Tildesley;
  // notes §3): alpha_0 = 3/20 when forces depend on positions only, 3/16 otherwise.
  const bool velocity_forces = law_.normal_damping > 0.0 || friction_;
  const double a0 = velocity_forces ? 3.0 / 16.0 : 3.0 / 20.0;
  const double a1 = 251.0 / 360.0, a3 = 11.0 / 18.0, a4 = 1.0 / 6.0, a5 = 1.0 / 60.0;
  ParticleState& s = s_;
  // scaled derivatives 2..5 (the first, dt v and dt w, is carried by v and w: v' = v +
  // (change of dt v)/dt, with no round trip through dt v)
  V3 *g2 = g_[1].data(), *g3 = g_[2].data(), *g4 = g_[3].data(), *g5 = g_[4].data();
  V3 *h2 = h_[1].data(), *h3 = h_[2].data(), *h4 = h_[3].data(), *h5 = h_[4].data();
  // predictor: Taylor (Pascal triangle) on the scaled derivatives; rotation as the
  // increment of the rotation vector, composed onto q
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    s.x[i] += dt_ * s.v[i] + g2[i] + g3[i] + g4[i] + g5[i];
    s.v[i] += inv_dt * (2.0 * g2[i] + 3.0 * g3[i] + 4.0 * g4[i] + 5.0 * g5[i]);
    g2[i] += 3.0 * g3[i] + 6.0 * g4[i] + 10.0 * g5[i];
    g3[i] += 4.0 * g4[i] + 10.0 * g5[i];
    g4[i] += 5.0 * g5[i];
    const V3 dphi = dt_ * s.w[i] + h2[i] + h3[i] + h4[i] + h5[i];
    s.q[i] = normalized(mul(quat_from_rotation_vector(dphi), s.q[i]));
    s.w[i] += inv_dt * (2.0 * h2[i] + 3.0 * h3[i] + 4.0 * h4[i] + 5.0 * h5[i]);
    h2[i] += 3.0 * h3[i] + 6.0 * h4[i] + 10.0 * h5[i];
    h3[i] += 4.0 * h4[i] + 10.0 * h5[i];
    h4[i] += 5.0 * h5[i];
  }
  heal();
  compute_forces();
  if (any_touching_) discover_touching_pairs();
  bool bad = false;
#pragma omp parallel for num_threads(threads_) schedule(static) reduction(|| : bad)
  for (std::int64_t i = 0; i < n; ++i) {
    const V3 d = (c2 * s.inv_mass[i]) * s.f[i] - g2[i];
    s.x[i] += a0 * d;
    s.v[i] += (a1 * inv_dt) * d;
    g2[i] += d;
    g3[i] += a3 * d;
    g4[i] += a4 * d;
    g5[i] += a5 * d;
    const V3 e = (c2 * s.inv_inertia[i]) * s.m[i] - h2[i];
    s.q[i] = normalized(mul(quat_from_rotation_vector(a0 * e), s.q[i]));
    s.w[i] += (a1 * inv_dt) * e;
    h2[i] += e;
    h3[i] += a3 * e;
    h4[i] += a4 * e;
    h5[i] += a5 * e;
    bad = bad || !finite3(s.x[i]) || !finite3(s.v[i]) || !finite3(s.w[i]);
  }
  check_finite(bad);
  remove_broken_loads();
}

}  // namespace fragkit::sim
