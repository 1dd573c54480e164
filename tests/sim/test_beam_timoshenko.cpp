// Timoshenko (shear-flexible) beam law: the analytic cantilever with its shear term at small
// and large Phi, Euler-Bernoulli as Phi -> 0, loads that are the exact gradient of the
// energy, objectivity, energy conservation in a run, and the stable-step bound.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "engine_fixtures.hpp"
#include "fragkit/error.hpp"
#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/sim/time_step.hpp"

using namespace fragkit::sim;
using fragkit::sim::test::chain;
using fragkit::sim::test::lattice_ball;
using fragkit::sim::test::unbreakable_scene;

namespace {
constexpr double kR = 1e-4;    // particle radius [m]
constexpr double kA = 2.2e-4;  // spacing [m] (no Hertz overlap)

// Unbreakable scene with the Timoshenko law and shear coefficient kappa.
Scene timoshenko_scene(double kappa) {
  Scene sc = unbreakable_scene();
  sc.beam.law = "timoshenko";
  sc.beam.shear_coefficient = kappa;
  return sc;
}

// Phi of a chain beam (d = 2 kR, l0 = kA) of the scene's material.
double chain_phi(const Scene& sc) {
  const double d = sc.beam.diameter_ratio * 2 * kR;
  return 0.75 * sc.beam.youngs_modulus / (sc.beam.shear_coefficient * sc.beam.shear_modulus) * d *
         d / (kA * kA);
}

Quat random_rotation(std::mt19937_64& rng, double max_angle) {
  std::uniform_real_distribution<double> u(-1, 1);
  V3 axis{u(rng), u(rng), u(rng)};
  return quat_from_rotation_vector((max_angle * std::abs(u(rng)) / norm(axis)) * axis);
}
}  // namespace

TEST_CASE(
    "Timoshenko: cantilever tip deflection F l^3/3EI + F l/(kappa G A), rotation F l^2/2EI, small "
    "and large Phi",
    "[sim][beam][timoshenko]") {
  // kappa 100: Phi = 0.016 (nearly Euler-Bernoulli); 0.9: Phi = 1.79; 0.05: Phi = 32
  const double kappa = GENERATE(100.0, 0.9, 0.05);
  const Scene sc = timoshenko_scene(kappa);
  const int n = 4;  // three elements: the shear term is Phi/(Phi + 36) of the deflection
  Engine e(sc, chain(n, kA, kR, 1e-2));
  const BeamStiffness st = beam_stiffness(e.material(), kR, kR, kA);
  const double ei = st.bending * kA;
  const double d = 2 * kR, kga = kappa * sc.beam.shear_modulus * std::numbers::pi * d * d / 4;
  const double phi = chain_phi(sc);
  INFO("kappa " << kappa << ", Phi " << phi);
  CHECK(st.bend_a == Approx((4 + phi) / (1 + phi)).epsilon(1e-14));
  CHECK(st.bend_b == Approx((2 - phi) / (1 + phi)).epsilon(1e-14));
  const double ell = (n - 1) * kA;
  const double tip = 1e-6 * ell;                                     // small: linear theory
  const double compliance = ell * ell * ell / (3 * ei) + ell / kga;  // Timoshenko cantilever
  const double force = tip / compliance;
  ParticleState& s = e.mutable_state();
  for (int k = 0; k < n; ++k) {
    const double x = k * kA;  // material coordinate along the beam
    // bending part plus the uniform shear strain F/(kappa G A); sections turn by the bending part
    // only
    s.x[k].y += force * x * x * (3 * ell - x) / (6 * ei) + force * x / kga;
    s.q[k] = quat_from_rotation_vector({0, 0, force * x * (2 * ell - x) / (2 * ei)});
    if (k > 0) {  // inextensible: keep each chord at its rest length
      const double dy = s.x[k].y - s.x[k - 1].y;
      s.x[k].x = s.x[k - 1].x + std::sqrt(kA * kA - dy * dy);
    }
  }
  e.refresh();
  REQUIRE(s.x[n - 1].y == Approx(force * compliance).epsilon(1e-9));
  REQUIRE(2 * std::asin(s.q[n - 1].z) == Approx(force * ell * ell / (2 * ei)).epsilon(1e-9));
  // the shear term's share of the deflection: (l/kGA)/(l^3/3EI + l/kGA) = Phi/(Phi + 4 (n-1)^2)
  const double shear_share = (ell / kga) / compliance;
  CHECK(shear_share == Approx(phi / (phi + 4.0 * (n - 1) * (n - 1))).epsilon(1e-12));
  // interior particles carry no net load: the shape is the element's exact static solution
  for (int k = 1; k < n - 1; ++k) {
    CHECK(norm(s.f[k]) < 1e-5 * force);
    CHECK(norm(s.m[k]) < 1e-5 * force * kA);
  }
  CHECK(s.f[n - 1].y == Approx(-force).epsilon(1e-5));
  CHECK(std::abs(s.f[n - 1].x) < 1e-5 * force);
  CHECK(norm(s.m[n - 1]) < 1e-5 * force * kA);
  CHECK(s.f[0].y == Approx(force).epsilon(1e-5));
  CHECK(s.m[0].z == Approx(force * ell).epsilon(1e-5));
  std::printf("Timoshenko cantilever, Phi %.3g: tip deflection %.6g m (shear share %.3g)\n", phi,
              s.x[n - 1].y, shear_share);
}

TEST_CASE("Timoshenko: as Phi -> 0 the loads tend to Euler-Bernoulli's",
          "[sim][beam][timoshenko]") {
  Scene eb = unbreakable_scene();
  Scene ti = timoshenko_scene(1e6);  // Phi = 1.6e-6
  const Packing p = lattice_ball(6 * kA, kA, 0.4 * kA, 0.05, 4, 1e-2);
  Engine a(eb, p), b(ti, p);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Engine* e : {&a, &b}) {
    rng.seed(2);
    ParticleState& s = e->mutable_state();
    for (std::size_t i = 0; i < s.size(); ++i) {
      s.x[i] += 0.01 * kA * V3{u(rng), u(rng), u(rng)};
      s.q[i] = random_rotation(rng, 0.02);
    }
    e->refresh();
  }
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < a.state().size(); ++i) {
    scale = std::max(scale, norm(a.state().f[i]));
    worst = std::max(worst, norm(a.state().f[i] - b.state().f[i]));
  }
  REQUIRE(scale > 0);
  // O(Phi) difference: shear 6/(1 + Phi), moments (4 + Phi)/(1 + Phi), (2 - Phi)/(1 + Phi)
  CHECK(worst < 1e-5 * scale);
  CHECK(b.energies().beam_elastic == Approx(a.energies().beam_elastic).epsilon(1e-5));
}

TEST_CASE("Timoshenko: force and torque are minus the gradient of the beam energy",
          "[sim][beam][timoshenko]") {
  // central differences of U (beam_loads<true>) in the position and a small rotation of end j
  const double kappa = GENERATE(0.9, 0.05, -1.0);
  BeamMaterial mat;
  mat.law = kappa > 0 ? BeamLaw::timoshenko : BeamLaw::euler_bernoulli;
  mat.shear_coefficient = std::abs(kappa) * 1e6;
  // no twist stiffness (same kappa G): the twist torque is a pure couple whose coupling to
  // bending is neglected (beam.hpp), so it is U's gradient to second order only
  mat.shear_modulus *= 1e-6;
  INFO("law " << (kappa > 0 ? "timoshenko" : "euler_bernoulli"));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    ParticleState s;
    s.add({0, 0, 0}, kR, 2500.0);
    const V3 d = ((2.0 + 0.3 * u(rng)) * kR) * (1.0 / std::sqrt(3.0)) * V3{1, 1, 1};
    s.add(d, kR * (1 + 0.2 * u(rng)), 2500.0);
    s.q[0] = random_rotation(rng, 3.0);
    s.q[1] = random_rotation(rng, 3.0);
    BeamSet b;
    b.add(s, mat, 0, 1, false);
    // deform: stretch, shear and turn both ends (bending up to 0.1 rad, twist)
    s.x[1] += 0.02 * kR * V3{u(rng), u(rng), u(rng)};
    s.q[0] = mul(random_rotation(rng, 0.1), s.q[0]);
    s.q[1] = mul(random_rotation(rng, 0.1), s.q[1]);
    const BeamLoads L = beam_loads<true>(b, 0, s);
    const double h = 1e-6 * kR, ha = 1e-6;
    const V3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int c = 0; c < 3; ++c) {
      ParticleState sp = s, sm = s;
      sp.x[1] += h * axes[c];
      sm.x[1] -= h * axes[c];
      const double dudx =
          (beam_loads<true>(b, 0, sp).energy - beam_loads<true>(b, 0, sm).energy) / (2 * h);
      const double fc = c == 0 ? L.f_j.x : c == 1 ? L.f_j.y : L.f_j.z;
      CHECK(-dudx == Approx(fc).margin(1e-6 * norm(L.f_j)));
      sp = s, sm = s;
      sp.q[1] = mul(quat_from_rotation_vector(ha * axes[c]), s.q[1]);
      sm.q[1] = mul(quat_from_rotation_vector(-ha * axes[c]), s.q[1]);
      const double dudr =
          (beam_loads<true>(b, 0, sp).energy - beam_loads<true>(b, 0, sm).energy) / (2 * ha);
      const double mc = c == 0 ? L.m_j.x : c == 1 ? L.m_j.y : L.m_j.z;
      CHECK(-dudr == Approx(mc).margin(1e-6 * (norm(L.m_j) + norm(L.m_i))));
    }
  }
}

TEST_CASE("Timoshenko: a large rigid rotation and translation give zero force and moment",
          "[sim][beam][timoshenko]") {
  Engine e(timoshenko_scene(0.2), lattice_ball(8 * kA, kA, 0.4 * kA, 0.05, 7, 1e-2));
  const Quat qr = quat_from_rotation_vector((2.0 / std::sqrt(14.0)) * V3{1, 2, 3});
  const M33 rr = rotation_matrix(qr);
  ParticleState& s = e.mutable_state();
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.x[i] = mul(rr, s.x[i] - V3{0, 0, 1e-2}) + V3{1e-3, -2e-3, 2e-2};
    s.q[i] = mul(qr, s.q[i]);
  }
  e.refresh();
  const double scale = beam_stiffness(e.material(), kR, kR, kA).axial * kA;
  double fmax = 0, mmax = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    fmax = std::max(fmax, norm(s.f[i]));
    mmax = std::max(mmax, norm(s.m[i]));
  }
  CHECK(fmax < 1e-10 * scale);
  CHECK(mmax < 1e-10 * scale * kA);
  CHECK(e.energies().beam_elastic < 1e-18 * scale * kA);
}

TEST_CASE("Timoshenko: energy is conserved without damping or breaking, at small and large Phi",
          "[sim][beam][timoshenko]") {
  const double kappa = GENERATE(0.9, 0.05);
  Engine e(timoshenko_scene(kappa), lattice_ball(6 * kA, kA, 0.48 * kA, 0.05, 21, 1e-2));
  std::mt19937_64 rng(21);
  std::normal_distribution<double> g(0.0, 1.0);
  ParticleState& s = e.mutable_state();
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.v[i] = 0.5 * V3{g(rng), g(rng), g(rng)};
    s.w[i] = (0.5 / s.radius[i]) * V3{g(rng), g(rng), g(rng)};
  }
  e.refresh();
  const double e0 = e.energies().total();
  double worst = 0.0;
  for (int k = 1; k <= 2000; ++k) {
    e.step();
    if (k % 20 == 0) worst = std::max(worst, std::abs(e.energies().total() - e0) / e0);
  }
  std::printf("Timoshenko kappa %g: energy drift over 2000 steps at dt = 0.2 x bound: %.3g\n",
              kappa, worst);
  // measured 1.4e-4 (kappa 0.9) and 2.1e-4 (0.05): the Gershgorin bound is less tight for
  // soft shear, so 0.2 x bound is a larger omega dt than for Euler-Bernoulli (7e-5)
  CHECK(worst < 3e-4);
  CHECK(e.broken() == 0);
}

TEST_CASE("Timoshenko: the stable step grows with Phi, a step above it is refused",
          "[sim][beam][timoshenko]") {
  // a bonded pair without contacts: the bound is the exact 2/omega_max of a Gershgorin row
  // sum, and softer shear can only raise it
  const Packing p = chain(2, kA, kR, 1e-2);
  const double eb = Engine(unbreakable_scene(), p).stable_step().bound;
  const double t09 = Engine(timoshenko_scene(0.9), p).stable_step().bound;
  const double t005 = Engine(timoshenko_scene(0.05), p).stable_step().bound;
  CHECK(t09 >= eb);
  CHECK(t005 >= t09);
  Scene sc = timoshenko_scene(0.05);
  sc.integration.time_step = 1.5 * t005;
  try {
    Engine e(sc, p);
    FAIL("time step above the Timoshenko bound accepted");
  } catch (const fragkit::Error& err) {
    CHECK_THAT(std::string(err.what()), Catch::Contains("stable bound"));
  }
  sc.integration.time_step = 0.9 * t005;
  CHECK(Engine(sc, p).time_step() == 0.9 * t005);
}

TEST_CASE(
    "Timoshenko: the stable step lies below the exact 2/omega_max of a bonded pair, at small and "
    "large Phi",
    "[sim][beam][timoshenko]") {
  // omega_max^2 = largest eigenvalue of M^(-1/2) K M^(-1/2), K the 12 x 12 stiffness of the
  // pair (positions and small rotations of both ends) by central differences of the loads;
  // contacts made negligible (E* = 1e-3 Pa), so the bound is the beams' Gershgorin bound
  const double kappa = GENERATE(1e6, 0.9, 0.05);
  BeamMaterial mat;
  mat.law = BeamLaw::timoshenko;
  mat.shear_coefficient = kappa;
  ParticleState s;
  s.add({0, 0, 0}, kR, 900.0);
  s.add({kA, 0, 0}, 1.1 * kR, 900.0);
  BeamSet b;
  b.add(s, mat, 0, 1, false);
  auto loads = [&](const ParticleState& st, double* g) {  // generalised forces on the 12 dofs
    const BeamLoads L = beam_loads<false>(b, 0, st);
    const V3 v[4] = {-1.0 * L.f_j, L.f_j, L.m_i, L.m_j};
    for (int k = 0; k < 4; ++k) g[3 * k] = v[k].x, g[3 * k + 1] = v[k].y, g[3 * k + 2] = v[k].z;
  };
  double mass[12], kmat[12][12];
  for (int c = 0; c < 12; ++c) {
    const int p = (c / 3) % 2, ax = c % 3;
    const bool rot = c >= 6;
    mass[c] = rot ? s.inertia[p] : s.mass[p];
    const double h = rot ? 1e-7 : 1e-7 * kA;
    V3 e{};
    (ax == 0 ? e.x : ax == 1 ? e.y : e.z) = h;
    ParticleState sp = s, sm = s;
    if (rot) {
      sp.q[p] = mul(quat_from_rotation_vector(e), s.q[p]);
      sm.q[p] = mul(quat_from_rotation_vector(-1.0 * e), s.q[p]);
    } else {
      sp.x[p] += e;
      sm.x[p] -= e;
    }
    double gp[12], gm[12];
    loads(sp, gp);
    loads(sm, gm);
    for (int r = 0; r < 12; ++r) kmat[r][c] = -(gp[r] - gm[r]) / (2 * h);
  }
  double a[12][12];
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 12; ++c)
      a[r][c] = 0.5 * (kmat[r][c] + kmat[c][r]) / std::sqrt(mass[r] * mass[c]);
  double x[12], lambda = 0;
  for (int r = 0; r < 12; ++r) x[r] = 1.0 + 0.1 * r;
  for (int it = 0; it < 2000; ++it) {  // power iteration
    double y[12], ny = 0;
    for (int r = 0; r < 12; ++r) {
      y[r] = 0;
      for (int c = 0; c < 12; ++c) y[r] += a[r][c] * x[c];
      ny += y[r] * y[r];
    }
    lambda = std::sqrt(ny);
    for (int r = 0; r < 12; ++r) x[r] = y[r] / lambda;
  }
  const double exact = 2.0 / std::sqrt(lambda);
  ContactParams cp;
  WallParams wp;
  ContactLaw law = ContactLaw::from_scene(cp, wp);
  law.e_star_pair = law.e_star_wall = 1e-3;
  const StableStep bound = stable_time_step(s, b, mat, law, 1.0);
  std::printf("Timoshenko pair, kappa %g: stable bound %.4g s, exact 2/omega_max %.4g s\n", kappa,
              bound.bound, exact);
  CHECK(bound.bound <= exact * (1 + 1e-6));
  CHECK(bound.bound >= 0.5 * exact);  // and not needlessly small
}

TEST_CASE(
    "Timoshenko: beam.law and beam.shear_coefficient are scene keys, bad values refused naming the "
    "key",
    "[sim][beam][timoshenko]") {
  const Scene sc = parse_scene("[beam]\nlaw = \"timoshenko\"\nshear_coefficient = 0.5\n", "t.toml");
  CHECK(sc.beam.law == "timoshenko");
  CHECK(sc.beam.shear_coefficient == 0.5);
  const Engine e(sc, chain(2, kA, kR, 1e-2));
  CHECK(e.material().law == BeamLaw::timoshenko);
  CHECK(e.material().shear_coefficient == 0.5);
  CHECK(Scene{}.beam.law == "euler_bernoulli");  // the default keeps the shear-rigid beams
  CHECK_THROWS_WITH(parse_scene("[beam]\nlaw = \"timoshenk\"\n", "t.toml"),
                    Catch::Contains("beam.law = \"timoshenk\"") &&
                        Catch::Contains("law is one of euler_bernoulli, timoshenko"));
  CHECK_THROWS_WITH(
      parse_scene("[beam]\nshear_coefficient = 0\n", "t.toml"),
      Catch::Contains("beam.shear_coefficient = 0") && Catch::Contains("0 < shear_coefficient"));
}
