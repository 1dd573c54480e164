// Hertz contacts: sphere-wall contact time and restitution; pair contact symmetry.
#include <catch2/catch.hpp>
#include <cmath>
#include <set>
#include <utility>

#include "engine_fixtures.hpp"
#include "fragkit/sim/contact.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/engine_state.hpp"

using namespace fragkit::sim;
using fragkit::sim::test::unbreakable_scene;

TEST_CASE("Contact: Hertz sphere-wall contact time is 2.87 (m^2/(R E*^2 v))^(1/5), restitution 1",
          "[sim][contact]") {
  const Integrator integ = GENERATE(Integrator::velocity_verlet, Integrator::gear5);
  Scene sc = unbreakable_scene();
  sc.integration.integrator = integ;
  sc.integration.safety = 0.05;
  const double r = 1e-4, v = 10.0;
  sc.impact.velocity = v;
  Packing p;
  p.position = {{0, 0, r}};  // just touching
  p.radius = {r};
  Engine e(sc, p);
  e.mutable_state().v[0] = {0, 0, -v};
  e.refresh();
  const double m = e.state().mass[0];
  const double es = e.contact_law().e_star_wall;
  // E* convention: 1/E* = (1-nu_p^2)/E_p + (1-nu_w^2)/E_w
  CHECK(es == Approx(1.0 / ((1 - 0.35 * 0.35) / 1.3e9 + (1 - 0.22 * 0.22) / 70e9)));
  // contact starts at t = 0 (touching); the end is interpolated between steps
  double t_out = -1, max_xi = 0, xi_prev = 0;
  for (long k = 0; k < 1000000; ++k) {
    e.step();
    const double xi = r - e.state().x[0].z;
    max_xi = std::max(max_xi, xi);
    if (k > 0 && xi <= 0) {
      t_out = e.time() - e.time_step() * (-xi) / (xi_prev - xi);
      break;
    }
    xi_prev = xi;
  }
  REQUIRE(t_out > 0);
  const double tc = 2.87 * std::pow(m * m / (r * es * es * v), 0.2);
  CHECK(t_out == Approx(tc).epsilon(2e-3));
  CHECK(max_xi == Approx(hertz_max_overlap(es, r, m, v)).epsilon(1e-3));
  CHECK(e.state().v[0].z == Approx(v).epsilon(1e-3));  // restitution 1 without damping
}

TEST_CASE("Contact: normal damping makes restitution < 1 and the dissipated work balances the loss",
          "[sim][contact]") {
  Scene sc = unbreakable_scene();
  sc.integration.safety = 0.05;
  sc.contact.normal_damping = 2e5;
  const double r = 1e-4, v = 10.0;
  sc.impact.velocity = v;
  Packing p;
  p.position = {{0, 0, r}};
  p.radius = {r};
  Engine e(sc, p);
  e.mutable_state().v[0] = {0, 0, -v};
  e.refresh();
  const double e0 = e.energies().total();
  for (long k = 0; k < 200000 && !(e.state().x[0].z > r && e.state().v[0].z > 0); ++k) e.step();
  const double e1 = e.energies().total();
  CHECK(e.state().v[0].z > 0);
  CHECK(e.state().v[0].z < 0.999 * v);
  CHECK(e1 + e.dissipated() == Approx(e0).epsilon(2e-3));
}

TEST_CASE("Contact: two unbonded overlapping particles repel with equal and opposite Hertz forces",
          "[sim][contact]") {
  Scene sc = unbreakable_scene();
  const double r1 = 1e-4, r2 = 1.2e-4, xi = 1e-6;
  Packing p;
  p.position = {{0, 0, 1e-2}, {r1 + r2 - xi, 0, 1e-2}};
  p.radius = {r1, r2};
  Engine e(sc, p);
  const double reff = r1 * r2 / (r1 + r2);
  const double expect =
      (4.0 / 3.0) * e.contact_law().e_star_pair * std::sqrt(reff) * std::pow(xi, 1.5);
  CHECK(e.state().f[1].x == Approx(expect).epsilon(1e-6));
  CHECK(e.state().f[0].x == Approx(-expect).epsilon(1e-6));
  CHECK(e.contact_law().e_star_pair == Approx(1.3e9 / (2 * (1 - 0.35 * 0.35))));
  CHECK(e.energies().contact_elastic ==
        Approx((8.0 / 15.0) * e.contact_law().e_star_pair * std::sqrt(reff) * std::pow(xi, 2.5))
            .epsilon(1e-6));
}

TEST_CASE("Contact: the neighbour list is not rebuilt by a common translation", "[sim][contact]") {
  Scene sc = unbreakable_scene();
  Packing p = fragkit::sim::test::lattice_ball(8 * 2.2e-4, 2.2e-4, 1e-4, 0.02, 5, 1e-2);
  Engine e(sc, p);
  for (auto& v : e.mutable_state().v) v = {0, 0, 50.0};
  e.refresh();
  const auto builds = e.neighbour_builds();
  const double z0 = e.state().x[0].z;
  for (int k = 0; k < 200; ++k) e.step();
  CHECK(e.neighbour_builds() == builds);
  CHECK(e.state().x[0].z - z0 > 100 * e.time_step() * 50.0 * 0.99);  // it did move
}

TEST_CASE(
    "Contact: Coulomb friction opposes sliding, is capped by mu F_n and only exists with mu > 0",
    "[sim][contact]") {
  const double r = 1e-4, xi = 1e-6;
  Packing p;
  p.position = {{0, 0, 1e-2}, {2 * r - xi, 0, 1e-2}};
  p.radius = {r, r};
  for (double mu : {0.0, 0.5}) {
    Scene sc = unbreakable_scene();
    sc.contact.friction_coefficient = mu;
    Engine e(sc, p);
    e.mutable_state().v[1] = {0, 1.0, 0};  // sliding along +y
    e.refresh();
    const ParticleState& s = e.state();
    const double fn = hertz_force(e.contact_law().e_star_pair, 0.5 * r, xi);
    const double m_eff = 0.5 * s.mass[0];
    const double ft = std::min(mu * fn, e.contact_law().tangential_damping * m_eff * 1.0);
    CHECK(s.f[1].x == Approx(fn).epsilon(1e-9));
    CHECK(s.f[1].y == Approx(-ft).margin(1e-15 * fn));
    CHECK(s.f[0].y == Approx(ft).margin(1e-15 * fn));
    // torque on 1 from a force at its contact point -r n: (-r x) x (-ft y) = +r ft z
    CHECK(s.m[1].z == Approx(r * ft).margin(1e-15 * fn * r));
    CHECK(s.m[0].z == Approx(r * ft).margin(1e-15 * fn * r));
    if (mu > 0) CHECK(ft > 0);
  }
}

TEST_CASE(
    "Contact: through an impact every touching pair is listed at every step, with about as few "
    "rebuilds as the exact rule",
    "[sim][contact]") {
  // the engine checks the list inside the predictor pass, from the predicted mean
  // displacement (Engine::list_centre); brute force over all pairs at every step, and a
  // shadow list rebuilt by the exact rule (needs_rebuild: the true mean) for the count
  Scene sc;
  sc.integration.threads = GENERATE(1, 2);
  sc.integration.integrator = GENERATE(Integrator::velocity_verlet, Integrator::gear5);
  Packing p =
      fragkit::sim::test::lattice_ball(8 * 2.2e-4, 2.2e-4, 1.1e-4, 0.03, 5, 4.05 * 2.2e-4 + 1.1e-4);
  Engine e(sc, p);
  for (auto& v : e.mutable_state().v) v = {0, 0, -150.0};
  e.refresh();
  double rsum = 0.0;
  for (double r : e.state().radius) rsum += r;
  NeighbourList shadow(sc.integration.neighbour_skin * rsum /
                       static_cast<double>(e.state().size()));
  shadow.build(e.state());
  const std::int64_t builds0 = e.neighbour_builds();
  std::int64_t shadow_rebuilds = 0, missing = 0;
  const std::int32_t n = static_cast<std::int32_t>(e.state().size());
  for (int k = 0; k < 1500; ++k) {
    e.step();
    if (shadow.needs_rebuild(e.state())) shadow.build(e.state()), ++shadow_rebuilds;
    const EngineState st = e.state_snapshot();
    std::set<std::pair<std::int32_t, std::int32_t>> listed;
    for (std::size_t q = 0; q < st.pair_first.size(); ++q)
      listed.insert({st.pair_first[q], st.pair_second[q]});
    const ParticleState& s = e.state();
    for (std::int32_t i = 0; i < n; ++i)
      for (std::int32_t j = i + 1; j < n; ++j) {
        const double rr = s.radius[i] + s.radius[j];
        if (norm2(s.x[j] - s.x[i]) < rr * rr && !listed.count({i, j})) ++missing;
      }
  }
  const std::int64_t rebuilds = e.neighbour_builds() - builds0;
  INFO("rebuilds " << rebuilds << ", exact rule " << shadow_rebuilds << ", broken " << e.broken());
  CHECK(missing == 0);
  CHECK(shadow_rebuilds >= 5);
  CHECK(rebuilds <= shadow_rebuilds + shadow_rebuilds / 10 + 1);
}
