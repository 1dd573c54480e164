// The two integrators: velocity Verlet with an exact-exponential quaternion update, and
// the 6-value (5th-order) Gear predictor-corrector (docs/model.md §6).
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "fragkit/sim/engine.hpp"
#include "simd4.hpp"

namespace fragkit::sim {
namespace {

inline bool finite3(V3 a) { return std::isfinite(a.x + a.y + a.z); }

}  // namespace

void Engine::finish_list_check(V3 tail_sum, bool tail_moved) {
  // the per-thread sums of the predictor pass (partial_ [0, 4) per thread), in thread order
  const std::size_t n = s_.size();
  V3 sum{};
  bool moved = tail_moved;
  for (int t = 0; t < threads_; ++t) {
    sum += V3{partial_[t * kPad + 0], partial_[t * kPad + 1], partial_[t * kPad + 2]};
    moved = moved || partial_[t * kPad + 3] > 0.0;
  }
  sum += tail_sum;
  const V3 mean = (1.0 / static_cast<double>(n)) * sum;
  list_step_ = mean - list_mean_;
  list_mean_ = mean;
  list_checked_ = true;
  list_moved_ = moved;
}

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
  // the list check in the same pass (NeighbourList::margin): each particle's displacement
  // since the build against its margin, measured from the predicted mean c; their sum
  const V3* xr = nl_.reference_positions().data();
  const double* margin = nl_.margins();
  const bool track = nl_.reference_positions().size() == s.size() && n >= 2;
  const V3 c = list_centre();
  for (int t = 0; t < threads_; ++t) std::fill_n(&partial_[t * kPad], 4, 0.0);  // idle threads
  // half kick + drift; spheres: q(t+dt) = exp(dt w) q(t) with w in the world frame. Four
  // particles a vector (simd4.hpp), the lines of the scalar loop for the last n % 4.
  const std::int64_t blocks = n / 4;
#pragma omp parallel num_threads(threads_)
  {
    using namespace simd4;
    const vd zero = {0.0, 0.0, 0.0, 0.0};
    W3 sum{zero, zero, zero};
    vd moved = zero;  // > 0 in a lane that met a particle beyond its margin
#pragma omp for schedule(static) nowait
    for (std::int64_t b = 0; b < blocks; ++b) {
      const std::int64_t i = 4 * b;
      const W3 v = load4(&s.v[i]) + (h * load4(&s.inv_mass[i])) * load4(&s.f[i]);
      const W3 x = load4(&s.x[i]) + dt * v;
      const W3 w = load4(&s.w[i]) + (h * load4(&s.inv_inertia[i])) * load4(&s.m[i]);
      store4(&s.v[i], v);
      store4(&s.x[i], x);
      store4(&s.w[i], w);
      W3 phi = dt * w;
      const vd a2 = dot(phi, phi);
      vd cs, sn;
      rotation_series(a2, cs, sn);
      for (int l = 0; l < 4; ++l)  // quat_from_rotation_vector's large-angle branch
        if (!(a2[l] < kSmallRotation2)) {
          const Quat e = quat_from_rotation_vector(V3{phi.x[l], phi.y[l], phi.z[l]});
          cs[l] = e.w, sn[l] = 1.0;
          phi.x[l] = e.x, phi.y[l] = e.y, phi.z[l] = e.z;
        }
      const WQ e{cs, sn * phi.x, sn * phi.y, sn * phi.z};
      const WQ q = mul(e, load4(&s.q[i]));
      const vd inv = 1.0 / vsqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);  // normalized
      store4(&s.q[i], WQ{q.w * inv, q.x * inv, q.y * inv, q.z * inv});
      if (track) {
        const W3 d = x - load4(&xr[i]);
        sum = sum + d;
        const W3 e3 = d - W3{zero + c.x, zero + c.y, zero + c.z};
        const vd m = load4(&margin[i]);  // beyond_margin, four lanes
        moved += dot(e3, e3) > m * m ? vd{1.0, 1.0, 1.0, 1.0} : zero;
      }
    }
    const int t = omp_get_thread_num();
    partial_[t * kPad + 0] = sum.x[0] + sum.x[1] + sum.x[2] + sum.x[3];
    partial_[t * kPad + 1] = sum.y[0] + sum.y[1] + sum.y[2] + sum.y[3];
    partial_[t * kPad + 2] = sum.z[0] + sum.z[1] + sum.z[2] + sum.z[3];
    partial_[t * kPad + 3] = moved[0] + moved[1] + moved[2] + moved[3];
  }
  V3 tail_sum{};
  bool tail_moved = false;
  for (std::int64_t i = 4 * blocks; i < n; ++i) {
    s.v[i] += (h * s.inv_mass[i]) * s.f[i];
    s.x[i] += dt * s.v[i];
    s.w[i] += (h * s.inv_inertia[i]) * s.m[i];
    s.q[i] = normalized(mul(quat_from_rotation_vector(dt * s.w[i]), s.q[i]));
    if (track) {
      const V3 d = s.x[i] - xr[i];
      tail_sum += d;
      tail_moved = tail_moved || beyond_margin(d - c, margin[i]);
    }
  }
  if (track) finish_list_check(tail_sum, tail_moved);
  update_neighbour_list();  // before healing: it decides which candidates heal checks
  heal();
  compute_forces();
  if (any_touching_) discover_touching_pairs();
  // second half kick, 4 particles a vector, and the finiteness check (as finite3)
  bool bad = false;
#pragma omp parallel num_threads(threads_) reduction(|| : bad)
  {
    using namespace simd4;
    vd nonfinite = {0.0, 0.0, 0.0, 0.0};  // NaN in a lane that met a NaN or an infinity
#pragma omp for schedule(static) nowait
    for (std::int64_t b = 0; b < blocks; ++b) {
      const std::int64_t i = 4 * b;
      const W3 v = load4(&s.v[i]) + (h * load4(&s.inv_mass[i])) * load4(&s.f[i]);
      const W3 w = load4(&s.w[i]) + (h * load4(&s.inv_inertia[i])) * load4(&s.m[i]);
      store4(&s.v[i], v);
      store4(&s.w[i], w);
      const W3 x = load4(&s.x[i]);
      const vd sx = x.x + x.y + x.z, sv = v.x + v.y + v.z, sw = w.x + w.y + w.z;
      nonfinite += (sx - sx) + (sv - sv) + (sw - sw);  // 0 unless a sum is not finite
    }
    for (int l = 0; l < 4; ++l) bad = bad || nonfinite[l] != 0.0;
  }
  for (std::int64_t i = 4 * blocks; i < n; ++i) {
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
  // Gear corrector coefficients for second-order equations, 6 values (Allen-Tildesley app. E;
  // docs/model.md §6): alpha_0 = 3/20 when forces depend on positions only, 3/16 otherwise.
  const bool velocity_forces = law_.normal_damping > 0.0 || friction_;
  const double a0 = velocity_forces ? 3.0 / 16.0 : 3.0 / 20.0;
  const double a1 = 251.0 / 360.0, a3 = 11.0 / 18.0, a4 = 1.0 / 6.0, a5 = 1.0 / 60.0;
  ParticleState& s = s_;
  // scaled derivatives 2..5 (the first, dt v and dt w, is carried by v and w: v' = v +
  // (change of dt v)/dt, with no round trip through dt v)
  V3 *g2 = g_[1].data(), *g3 = g_[2].data(), *g4 = g_[3].data(), *g5 = g_[4].data();
  V3 *h2 = h_[1].data(), *h3 = h_[2].data(), *h4 = h_[3].data(), *h5 = h_[4].data();
  // the list check in the same pass, as in step_verlet
  const V3* xr = nl_.reference_positions().data();
  const double* margin = nl_.margins();
  const bool track = nl_.reference_positions().size() == s.size() && n >= 2;
  const V3 c = list_centre();
  for (int t = 0; t < threads_; ++t) std::fill_n(&partial_[t * kPad], 4, 0.0);  // idle threads
#pragma omp parallel num_threads(threads_)
  {
    // predictor: Taylor (Pascal triangle) on the scaled derivatives; rotation as the
    // increment of the rotation vector, composed onto q
    V3 sum{};
    double moved = 0.0;
#pragma omp for schedule(static) nowait
    for (std::int64_t i = 0; i < n; ++i) {
      s.x[i] += dt_ * s.v[i] + g2[i] + g3[i] + g4[i] + g5[i];
      if (track) {
        const V3 d = s.x[i] - xr[i];
        sum += d;
        moved += beyond_margin(d - c, margin[i]) ? 1.0 : 0.0;
      }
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
    const int t = omp_get_thread_num();
    partial_[t * kPad + 0] = sum.x, partial_[t * kPad + 1] = sum.y, partial_[t * kPad + 2] = sum.z;
    partial_[t * kPad + 3] = moved;
  }
  if (track) finish_list_check(V3{}, false);
  update_neighbour_list();  // before healing: it decides which candidates heal checks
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
