// Engine set-up: bad packings are refused with messages naming the entry; the step loop
// allocates nothing.
#include <catch2/catch.hpp>
#include <string>

#include "engine_fixtures.hpp"
#include "fragkit/error.hpp"
#include "fragkit/sim/engine.hpp"

using namespace fragkit::sim;
using fragkit::sim::test::chain;
using fragkit::sim::test::lattice_ball;
using fragkit::sim::test::unbreakable_scene;

namespace {
std::string error_of(const Packing& p) {
  try {
    Engine e(unbreakable_scene(), p);
  } catch (const fragkit::Error& err) {
    CHECK(err.kind() == fragkit::Error::Kind::data);
    return err.what();
  }
  return "";
}
}  // namespace

TEST_CASE("Engine: bad packings are refused naming the entry and the rule", "[sim][engine]") {
  CHECK_THAT(error_of(Packing{}), Catch::Contains("no particles"));
  Packing p = chain(3, 2.2e-4, 1e-4);
  p.radius.pop_back();
  CHECK_THAT(error_of(p), Catch::Contains("3 positions but 2 radii"));
  p = chain(3, 2.2e-4, 1e-4);
  p.radius[1] = -1e-4;
  CHECK_THAT(error_of(p), Catch::Contains("radius[1] = -0.0001, expected a finite value > 0"));
  p = chain(3, 2.2e-4, 1e-4);
  p.bonds.push_back({1, 7});
  CHECK_THAT(error_of(p),
             Catch::Contains("bond 2 = (1, 7): expected two different indices in [0, 3)"));
  p = chain(3, 2.2e-4, 1e-4);
  p.bonds.push_back({2, 2});
  CHECK_THAT(error_of(p), Catch::Contains("bond 2 = (2, 2)"));
  p = chain(3, 2.2e-4, 1e-4);
  p.position[2] = p.position[1];
  CHECK_THAT(error_of(p), Catch::Contains("particles 1 and 2 are at the same position"));
}

TEST_CASE("Engine: the step loop allocates nothing (memory held is constant)", "[sim][engine]") {
  const Integrator integ = GENERATE(Integrator::velocity_verlet, Integrator::gear5);
  Scene sc = unbreakable_scene();
  sc.integration.integrator = integ;
  sc.breaking = Scene{}.breaking;  // real thresholds: beams may break
  Engine e(sc, lattice_ball(6 * 2.2e-4, 2.2e-4, 0.5 * 2.2e-4, 0.03, 1, 1e-2));
  for (auto& v : e.mutable_state().v) v = {0, 0, -0.5};
  e.refresh();
  e.step();
  const std::size_t bytes = e.memory_bytes();
  for (int k = 0; k < 300; ++k) e.step();
  CHECK(e.memory_bytes() == bytes);
}
