// Beam element: static answers of a clamped chain, objectivity, order independence and
// the exact balance of force and moment (docs/validation.md §1).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "engine_fixtures.hpp"
#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/engine.hpp"

using namespace fragkit::sim;
using fragkit::sim::test::chain;
using fragkit::sim::test::lattice_ball;
using fragkit::sim::test::unbreakable_scene;

namespace {
constexpr double kR = 1e-4;    // particle radius [m]
constexpr double kA = 2.2e-4;  // spacing [m] (no Hertz overlap)
}  // namespace

TEST_CASE(
    "Beam: clamped chain with tip load F balances at deflection F l^3/3EI and rotation F l^2/2EI",
    "[sim][beam]") {
  Scene sc = unbreakable_scene();
  const int n = 11;
  Engine e(sc, chain(n, kA, kR, 1e-2));
  const double ei = beam_stiffness(e.material(), kR, kR, kA).bending * kA;
  const double ell = (n - 1) * kA;
  const double tip = 1e-6 * ell;                            // small: linear theory
  const double force = 3.0 * ei * tip / (ell * ell * ell);  // F from delta = F l^3 / (3 EI)
  ParticleState& s = e.mutable_state();
  for (int k = 0; k < n; ++k) {
    const double x = k * kA;                               // material coordinate along the beam
    s.x[k].y += force * x * x * (3 * ell - x) / (6 * ei);  // Euler-Bernoulli cantilever shape
    s.q[k] = quat_from_rotation_vector({0, 0, force * x * (2 * ell - x) / (2 * ei)});
    if (k > 0) {  // inextensible: keep each chord at its rest length
      const double dy = s.x[k].y - s.x[k - 1].y;
      s.x[k].x = s.x[k - 1].x + std::sqrt(kA * kA - dy * dy);
    }
  }
  e.refresh();
  // the analytic shape: tip deflection and rotation are those of the formulas
  REQUIRE(s.x[n - 1].y == Approx(force * ell * ell * ell / (3 * ei)).epsilon(1e-9));
  REQUIRE(2 * std::asin(s.q[n - 1].z) == Approx(force * ell * ell / (2 * ei)).epsilon(1e-9));
  // ... is in equilibrium with F at the tip: interior particles carry no net load
  for (int k = 1; k < n - 1; ++k) {
    CHECK(norm(s.f[k]) < 1e-5 * force);
    CHECK(norm(s.m[k]) < 1e-5 * force * kA);
  }
  CHECK(s.f[n - 1].y == Approx(-force).epsilon(1e-5));
  CHECK(std::abs(s.f[n - 1].x) < 1e-5 * force);
  CHECK(norm(s.m[n - 1]) < 1e-5 * force * kA);
  // clamp reaction: force F and moment F l
  CHECK(s.f[0].y == Approx(force).epsilon(1e-5));
  CHECK(s.m[0].z == Approx(force * ell).epsilon(1e-5));
}

TEST_CASE("Beam: axial extension F l/(EA) and twist T l/(GJ) of a chain are in equilibrium",
          "[sim][beam]") {
  Scene sc = unbreakable_scene();
  const int n = 6;
  Engine e(sc, chain(n, kA, kR, 1e-2));
  const BeamStiffness st = beam_stiffness(e.material(), kR, kR, kA);
  const double ea = st.axial * kA, gj = st.twist * kA, ell = (n - 1) * kA;
  const double force = 1e-6 * ea, torque = 1e-6 * gj / ell;
  ParticleState& s = e.mutable_state();
  for (int k = 0; k < n; ++k) {
    const double x = k * kA;
    s.x[k].x = x * (1.0 + force / ea);
    s.q[k] = quat_from_rotation_vector({torque * x / gj, 0, 0});
  }
  e.refresh();
  for (int k = 1; k < n - 1; ++k) {
    CHECK(norm(s.f[k]) < 1e-6 * force);
    CHECK(norm(s.m[k]) < 1e-6 * torque);
  }
  CHECK(s.f[n - 1].x == Approx(-force).epsilon(1e-6));
  CHECK(s.m[n - 1].x == Approx(-torque).epsilon(1e-6));
}

TEST_CASE("Beam: a large rigid rotation and translation give zero force and moment",
          "[sim][beam]") {
  Scene sc = unbreakable_scene();
  Packing p = lattice_ball(8 * kA, kA, 0.4 * kA, 0.05, 7, 1e-2);
  Engine e(sc, p);
  REQUIRE(e.beams().size() > 1000);
  const V3 axis = (1.0 / std::sqrt(14.0)) * V3{1, 2, 3};
  const Quat qr = quat_from_rotation_vector(2.0 * axis);  // 115 degrees
  const M33 rr = rotation_matrix(qr);
  ParticleState& s = e.mutable_state();
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.x[i] = mul(rr, s.x[i] - V3{0, 0, 1e-2}) + V3{1e-3, -2e-3, 2e-2};
    s.q[i] = mul(qr, s.q[i]);
  }
  e.refresh();
  const double scale = beam_stiffness(e.material(), kR, kR, kA).axial * kA;  // force at unit strain
  double fmax = 0, mmax = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    fmax = std::max(fmax, norm(s.f[i]));
    mmax = std::max(mmax, norm(s.m[i]));
  }
  CHECK(fmax < 1e-10 * scale);
  CHECK(mmax < 1e-10 * scale * kA);
  CHECK(e.energies().beam_elastic < 1e-18 * scale * kA);
}

TEST_CASE("Beam: swapping the two ends of a deformed beam gives the same loads", "[sim][beam]") {
  Scene sc = unbreakable_scene();
  const V3 xa{0, 0, 1e-2}, xb{1.5e-4, 0.8e-4, 1e-2 + 0.5e-4};
  auto make = [&](bool swapped) {
    Packing p;
    p.position = swapped ? std::vector<Vec3>{{xb.x, xb.y, xb.z}, {xa.x, xa.y, xa.z}}
                         : std::vector<Vec3>{{xa.x, xa.y, xa.z}, {xb.x, xb.y, xb.z}};
    p.radius = {kR, kR};
    p.bonds = {{0, 1}};
    return p;
  };
  Engine e1(sc, make(false)), e2(sc, make(true));
  // the same physical deformation: particle A rotated, B displaced and rotated
  const Quat qa = quat_from_rotation_vector({0.01, -0.02, 0.03});
  const Quat qb = quat_from_rotation_vector({-0.015, 0.005, 0.02});
  const V3 db{2e-7, -1e-7, 3e-7};
  auto deform = [&](Engine& e, int ia, int ib) {
    ParticleState& s = e.mutable_state();
    s.q[ia] = qa;
    s.q[ib] = qb;
    s.x[ib] += db;
    e.refresh();
  };
  deform(e1, 0, 1);
  deform(e2, 1, 0);
  const ParticleState &s1 = e1.state(), &s2 = e2.state();
  const double fs = norm(s1.f[0]), ms = norm(s1.m[0]) + norm(s1.m[1]);
  REQUIRE(fs > 0);
  for (int k = 0; k < 2; ++k) {
    CHECK(norm(s1.f[k] - s2.f[1 - k]) < 1e-12 * fs);
    CHECK(norm(s1.m[k] - s2.m[1 - k]) < 1e-12 * ms);
  }
}

TEST_CASE("Beam: total force and moment of a deformed free cluster vanish", "[sim][beam]") {
  Scene sc = unbreakable_scene();
  Packing p = lattice_ball(8 * kA, kA, 0.48 * kA, 0.05, 11, 1e-2);  // some Hertz overlaps too
  Engine e(sc, p);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  ParticleState& s = e.mutable_state();
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.x[i] += 0.01 * kA * V3{u(rng), u(rng), u(rng)};
    s.q[i] = quat_from_rotation_vector(0.02 * V3{u(rng), u(rng), u(rng)});
  }
  e.refresh();
  REQUIRE(e.contact_pairs() > 0);
  V3 c{};
  for (std::size_t i = 0; i < s.size(); ++i) c += s.x[i];
  c = (1.0 / s.size()) * c;
  V3 fsum{}, lsum{};
  double fabs = 0, labs = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    fsum += s.f[i];
    lsum += cross(s.x[i] - c, s.f[i]) + s.m[i];
    fabs += norm(s.f[i]);
    labs += norm(cross(s.x[i] - c, s.f[i])) + norm(s.m[i]);
  }
  REQUIRE(fabs > 0);
  CHECK(norm(fsum) < 1e-12 * fabs);
  CHECK(norm(lsum) < 1e-12 * labs);
}

TEST_CASE("Beam: breaking rule of Eq. (1) uses eps|eps|, so compression alone never breaks",
          "[sim][beam]") {
  BeamLoads L{};
  L.sin2_i = L.sin2_j = 0.0;
  L.cos_i = L.cos_j = 1.0;
  const double eps_th = 0.02, theta_th = 1.0 * std::numbers::pi / 180;
  L.strain = 0.0199;
  CHECK(breaking_test(L, eps_th, theta_th) == BreakMode::none);
  L.strain = 0.0201;
  CHECK(breaking_test(L, eps_th, theta_th) == BreakMode::stretching);
  L.strain = -0.5;
  CHECK(breaking_test(L, eps_th, theta_th) == BreakMode::none);
  // bending: Theta = 0.99 Theta_th holds, 1.01 breaks; compression raises the resistance
  L.strain = 0.0;
  L.sin2_i = std::pow(std::sin(0.99 * theta_th), 2), L.cos_i = std::cos(0.99 * theta_th);
  CHECK(breaking_test(L, eps_th, theta_th) == BreakMode::none);
  L.sin2_i = std::pow(std::sin(1.01 * theta_th), 2), L.cos_i = std::cos(1.01 * theta_th);
  CHECK(breaking_test(L, eps_th, theta_th) == BreakMode::bending);
  L.strain = -0.005;  // term -1/16: needs Theta >= (17/16) Theta_th
  CHECK(breaking_test(L, eps_th, theta_th) == BreakMode::none);
  // combined: half of each breaks
  L.strain = 0.02 * std::sqrt(0.5);
  L.sin2_i = std::pow(std::sin(0.5001 * theta_th), 2), L.cos_i = std::cos(0.5001 * theta_th);
  CHECK(breaking_test(L, eps_th, theta_th) != BreakMode::none);
  // large angles beyond 90 degrees are measured correctly (Theta_th = 200 degrees)
  const double big = 200.0 * std::numbers::pi / 180;
  L.strain = 0.0;
  L.sin2_i = std::pow(std::sin(2.0), 2), L.cos_i = std::cos(2.0);
  CHECK(breaking_test(L, eps_th, big) == BreakMode::none);
  L.strain = 0.02 * std::sqrt(1.0 - 2.0 / big + 1e-6);  // terms 0.427 + 0.573
  CHECK(breaking_test(L, eps_th, big) == BreakMode::bending);
  L.strain = 0.02 * std::sqrt(1.0 - 2.0 / big - 1e-6);
  CHECK(breaking_test(L, eps_th, big) == BreakMode::none);
}
