// Healing: new undeformed beams between pressed pairs (docs/model.md §5).
#include <catch2/catch.hpp>
#include <cmath>

#include "engine_fixtures.hpp"
#include "fragkit/sim/engine.hpp"

using namespace fragkit::sim;

namespace {
constexpr double kR = 1e-4;

// A bonded, slightly overlapping pair spinning about z: bends until the beam breaks in
// bending (Theta_th = 1 degree) while the pair stays pressed together.
Scene spinning_scene() {
  Scene sc;
  sc.integration.threads = 1;
  sc.breaking.threshold_bending_deg = 1.0;
  sc.breaking.threshold_strain = 0.02;
  return sc;
}
// distance: between the centres [m] (default: overlapping by 1e-3 r)
Engine spinning_pair(const Scene& sc, double distance = 2 * kR - 1e-3 * kR) {
  Packing p;
  p.position = {{0, 0, 1e-2}, {distance, 0, 1e-2}};
  p.radius = {kR, kR};
  p.bonds = {{0, 1}};
  Engine e(sc, p);
  e.mutable_state().w[0] = {0, 0, 1e6};
  e.mutable_state().w[1] = {0, 0, 1e6};
  e.refresh();
  return e;
}
long step_until(Engine& e, long max, bool (*cond)(const Engine&)) {
  for (long k = 0; k < max; ++k) {
    e.step();
    if (cond(e)) return e.step_count();
  }
  return -1;
}
}  // namespace

TEST_CASE(
    "Healing: t_h = 0 heals a pressed broken pair at the next step, with zero force and energy",
    "[sim][healing]") {
  Scene sc = spinning_scene();
  sc.healing.healing_time = 0.0;
  sc.integration.safety = 0.05;
  Engine e = spinning_pair(sc);
  const double e0 = e.energies().total();
  const long nb = step_until(e, 200000, [](const Engine& x) { return !x.last_breaks().empty(); });
  REQUIRE(nb > 0);
  CHECK(e.last_heals().empty());  // never in the step it broke
  CHECK(e.last_breaks()[0].mode == BreakMode::bending);
  const double before = e.energies().total() + e.broken_energy() + e.dissipated();
  e.step();
  REQUIRE(e.last_heals().size() == 1);
  CHECK(e.healed() == 1);
  CHECK(e.beams().intact[0] == 1);
  CHECK(e.beams().heal_count[0] == 1);
  // the new beam is undeformed: no elastic energy, no beam load beyond Hertz
  const Energies en = e.energies();
  CHECK(en.beam_elastic < 1e-20 * e0);
  CHECK(en.total() + e.broken_energy() + e.dissipated() == Approx(before).epsilon(1e-6));
  // and the whole break-heal history conserves energy (broken beams' energy booked as
  // lost) to the integrator's O(dt^2) error per break: 7e-4 measured at 0.05 x bound
  for (int k = 0; k < 8000; ++k) e.step();
  CHECK(e.healed() >= 5);
  CHECK(e.energies().total() + e.broken_energy() + e.dissipated() == Approx(e0).epsilon(2e-3));
}

TEST_CASE("Healing: absent healing_time means broken beams stay broken", "[sim][healing]") {
  Scene sc = spinning_scene();
  Engine e = spinning_pair(sc);
  REQUIRE(step_until(e, 200000, [](const Engine& x) { return x.broken() > 0; }) > 0);
  for (int k = 0; k < 500; ++k) e.step();
  CHECK(e.healed() == 0);
  CHECK(e.beams().intact[0] == 0);
  CHECK(e.beams().heal_count.empty());  // no healing bookkeeping at all
}

TEST_CASE("Healing: t_h > 0 heals only after the pair was pressed for t_h", "[sim][healing]") {
  Scene sc = spinning_scene();
  Engine probe = spinning_pair(sc);
  const double dt = probe.time_step();
  sc.healing.healing_time = 25.5 * dt;
  Engine e = spinning_pair(sc);
  const long nb = step_until(e, 200000, [](const Engine& x) { return x.broken() > 0; });
  REQUIRE(nb > 0);
  const long nh = step_until(e, 1000, [](const Engine& x) { return x.healed() > 0; });
  CHECK(nh - nb == 26);  // pressed for 26 steps >= 25.5 dt
}

TEST_CASE("Healing: any_touching_pair bonds two unbonded pressed particles", "[sim][healing]") {
  Scene sc = spinning_scene();
  sc.healing.healing_time = 0.0;
  sc.healing.any_touching_pair = true;
  Packing p;
  p.position = {{0, 0, 1e-2}, {2 * kR - 1e-3 * kR, 0, 1e-2}};
  p.radius = {kR, kR};
  Engine e(sc, p);
  CHECK(e.beams().size() == 0);
  e.step();  // the pair is found pressed
  e.step();  // and healed at the next step
  REQUIRE(e.beams().size() == 1);
  CHECK(e.beams().intact[0] == 1);
  CHECK(e.healed() == 1);

  sc.healing.any_touching_pair = false;  // default: only broken pairs heal
  Engine f(sc, p);
  for (int k = 0; k < 10; ++k) f.step();
  CHECK(f.beams().size() == 0);
}

TEST_CASE(
    "Healing: pressed_below_rest_length heals a broken beam across a gap once compressed, overlap "
    "does not",
    "[sim][healing]") {
  // A beam across a gap (rest length 2.1 r, particles not touching) breaks in bending; then
  // the pair approaches by 1 % of r: closer than l0 but still apart.
  for (const bool below_rest : {false, true}) {
    Scene sc = spinning_scene();
    sc.healing.healing_time = 0.0;
    sc.healing.pressed_below_rest_length = below_rest;
    Engine e = spinning_pair(sc, 2.1 * kR);
    REQUIRE(step_until(e, 200000, [](const Engine& x) { return x.broken() > 0; }) > 0);
    const double d_break = e.state().x[1].x - e.state().x[0].x;
    const int steps = 100;
    // closes the distance by 0.01 r in `steps`
    const double u = 0.005 * kR / (steps * e.time_step());
    e.mutable_state().v[0] = {u, 0, 0};
    e.mutable_state().v[1] = {-u, 0, 0};
    for (int k = 0; k < steps && e.healed() == 0; ++k) e.step();
    const double d = e.state().x[1].x - e.state().x[0].x;
    CHECK(d > 2.0 * kR);  // never touching
    if (below_rest) {
      CHECK(d_break == Approx(2.1 * kR).epsilon(0.02));  // at the break: about the rest length
      REQUIRE(e.healed() == 1);
      CHECK(e.beams().intact[0] == 1);
      // undeformed at insertion: l0 is the distance then, at most one step's approach 2 u dt away
      CHECK(std::abs(e.beams().rest_length[0] - d) <= 2.0 * u * e.time_step() * (1 + 1e-9));
      CHECK(e.beams().rest_length[0] < 2.1 * kR);
      CHECK(e.energies().beam_elastic < 1e-25);
    } else {
      CHECK(e.healed() == 0);
      CHECK(e.beams().intact[0] == 0);
    }
  }
}

TEST_CASE(
    "Healing: t_h = 0 through an impact, no broken pair is left pressed after a step (none "
    "skipped)",
    "[sim][healing]") {
  // heal checks only the candidates that can be pressed before the next neighbour-list
  // build; with t_h = 0 every candidate pressed at the end of a step (positions do not
  // change after healing) must have healed, unless it broke in that step
  const double a = 2.2e-4;
  Scene sc;
  sc.integration.threads = GENERATE(1, 2);
  sc.breaking.threshold_bending_deg = 1.0;
  sc.healing.healing_time = 0.0;
  Engine e(sc, fragkit::sim::test::lattice_ball(10 * a, a, 0.5 * a, 0.03, 9, 5.05 * a + 0.5 * a));
  for (auto& v : e.mutable_state().v) v = {0, 0, -250.0};
  e.refresh();
  long missed = 0, checks = 0;
  for (int k = 0; k < 2500; ++k) {
    e.step();
    const BeamSet& b = e.beams();
    const ParticleState& s = e.state();
    for (std::size_t q = 0; q < b.size(); ++q) {
      if (b.intact[q] || b.broken_step[q] == e.step_count()) continue;
      ++checks;
      if (norm(s.x[b.j[q]] - s.x[b.i[q]]) < s.radius[b.i[q]] + s.radius[b.j[q]]) ++missed;
    }
  }
  INFO("broken " << e.broken() << ", healed " << e.healed() << ", builds " << e.neighbour_builds()
                 << ", checks " << checks);
  REQUIRE(e.healed() > 100);
  REQUIRE(e.broken() - e.healed() > 100);  // candidates left apart: dormant ones exist
  CHECK(missed == 0);
}
