// Engine::state_snapshot / restore: the dynamic state as plain data, without a file.
#include <catch2/catch.hpp>
#include <string>

#include "engine_fixtures.hpp"
#include "fragkit/error.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/simulation.hpp"

using namespace fragkit::sim;

namespace {
constexpr double kA = 2.2e-4;

// A small ball hitting the wall hard enough to break and heal beams (healing and disorder on,
// so the optional beam columns are in use); two threads.
Scene impact_scene() {
  Scene sc;
  sc.integration.threads = 2;
  sc.impact.velocity = 30.0;
  sc.healing.healing_time = 0.0;
  sc.breaking.weibull_shape = 3.0;
  sc.breaking.disorder_seed = 11;
  return sc;
}
Packing impact_packing() {
  return place_on_wall(test::lattice_ball(7 * kA, kA, 0.5 * kA, 0.03, 5));
}
Engine impact_engine() {
  Engine e(impact_scene(), impact_packing());
  for (auto& v : e.mutable_state().v) v = {0.0, 0.0, -30.0};
  e.refresh();
  return e;
}
}  // namespace

TEST_CASE("EngineState: a restored engine steps on bit-identically", "[sim][checkpoint]") {
  Engine whole = impact_engine();
  for (int k = 0; k < 600; ++k) whole.step();

  Engine first = impact_engine();
  for (int k = 0; k < 300; ++k) first.step();
  REQUIRE(first.broken() > 0);
  const EngineState st = first.state_snapshot();
  CHECK(st.thread_ranges.size() == 3);
  CHECK(st.beams.heal_count.size() == st.beams.size());

  Engine resumed(impact_scene(), impact_packing());
  resumed.restore(st);
  CHECK(resumed.step_count() == 300);
  for (int k = 0; k < 300; ++k) resumed.step();
  CHECK(resumed.time() == whole.time());
  CHECK(resumed.broken() == whole.broken());
  CHECK(resumed.healed() == whole.healed());
  CHECK(resumed.beams().intact == whole.beams().intact);
  CHECK(resumed.energies().total() == whole.energies().total());
  bool same_x = true;
  for (std::size_t i = 0; i < whole.state().size(); ++i)
    same_x = same_x && resumed.state().x[i].x == whole.state().x[i].x &&
             resumed.state().x[i].y == whole.state().x[i].y &&
             resumed.state().x[i].z == whole.state().x[i].z;
  CHECK(same_x);
}

TEST_CASE("EngineState: restore refuses a state that does not fit, naming the field",
          "[sim][checkpoint]") {
  Engine e = impact_engine();
  EngineState st = e.state_snapshot();
  SECTION("a particle column of the wrong length") {
    st.v.pop_back();
    CHECK_THROWS_WITH(e.restore(st),
                      Catch::Contains("EngineState::v has " + std::to_string(st.x.size() - 1) +
                                      " entries, expected " + std::to_string(st.x.size())));
  }
  SECTION("a beam joining a particle that does not exist") {
    st.beams.j[0] = static_cast<std::int32_t>(st.x.size());
    CHECK_THROWS_WITH(e.restore(st),
                      Catch::Contains("EngineState::beams.j") && Catch::Contains("outside [0, "));
  }
  SECTION("a missing healing column") {
    st.beams.pressed_time.clear();
    CHECK_THROWS_WITH(e.restore(st), Catch::Contains("EngineState::beams.pressed_time has 0"));
  }
  SECTION("other radii") {
    st.radius[0] *= 2.0;
    CHECK_THROWS_WITH(e.restore(st), Catch::Contains("radius differs"));
  }
}
