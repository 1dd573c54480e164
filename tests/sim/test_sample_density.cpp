// Which density a scene means (sample.density_kind): the particles' or the sphere's bulk density.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "engine_fixtures.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/sample_density.hpp"
#include "fragkit/sim/simulation.hpp"

using namespace fragkit::sim;
using fragkit::sim::test::lattice_ball;

namespace {
constexpr double kA = 2.2e-4;
double sphere_volume(double d) { return std::numbers::pi / 6.0 * d * d * d; }
}  // namespace

TEST_CASE("Density: bulk gives the sphere the mass rho_bulk pi D^3 / 6", "[sim][density]") {
  const Packing p = lattice_ball(9 * kA, kA, 0.5 * kA, 0.03, 3);
  Scene sc;
  sc.sample.sphere_diameter = 9 * kA;  // the sphere a packed sample is carved to
  sc.sample.density = 900.0;
  sc.sample.density_kind = DensityKind::bulk;
  const double phi = bulk_solid_fraction(sc.sample, p);
  CHECK(phi == Approx(p.mass(1.0) / sphere_volume(9 * kA)).epsilon(1e-15));
  CHECK(phi > 0.2);  // a real packing, not a degenerate one
  CHECK(phi < 0.8);
  const Engine e(sc, p);
  CHECK(e.state().total_mass() == Approx(900.0 * sphere_volume(9 * kA)).epsilon(1e-12));
  CHECK(
      e.state().mass[0] ==
      Approx(900.0 / phi * 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[0], 3)).epsilon(1e-14));
}

TEST_CASE("Density: particle (the default) is the particles' own density, bit for bit",
          "[sim][density]") {
  const Packing p = lattice_ball(9 * kA, kA, 0.5 * kA, 0.03, 3);
  Scene sc;
  CHECK(sc.sample.density_kind == DensityKind::particle);
  sc.sample.density = 1234.5;
  const Engine e(sc, p);
  const ParticleState ref = make_state(p, 1234.5);
  REQUIRE(e.state().size() == ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) CHECK(e.state().mass[i] == ref.mass[i]);
  CHECK(particle_density(sc.sample, p) == 1234.5);
}

TEST_CASE("Density: a packing file's bulk sphere is its bounding sphere", "[sim][density]") {
  const Packing p = lattice_ball(9 * kA, kA, 0.5 * kA, 0.03, 5);
  SampleParams s;
  s.packing_file = "ball.txt";  // only its being set matters here
  s.sphere_diameter = 1.0;      // ignored for a file
  s.density = 900.0;
  s.density_kind = DensityKind::bulk;
  const double d = 2 * p.bounding_radius();
  CHECK(bulk_sphere_diameter(s, p) == d);
  CHECK(p.mass(particle_density(s, p)) == Approx(900.0 * sphere_volume(d)).epsilon(1e-12));
}

TEST_CASE("Density: the run summary says which density was used", "[sim][density]") {
  const Packing p = lattice_ball(6 * kA, kA, 0.5 * kA, 0.03, 4);
  Scene sc;
  sc.sample.sphere_diameter = 6 * kA;
  sc.sample.density_kind = DensityKind::bulk;
  sc.impact.velocity = 1.0;
  sc.integration.threads = 1;
  sc.integration.max_time = 2e-7;
  sc.output.progress = false;
  const RunResult r = run_impact(sc, p);
  CHECK(r.summary.density_kind == "bulk");
  CHECK(r.summary.bulk_diameter == 6 * kA);
  CHECK(r.summary.bulk_density == Approx(900.0).epsilon(1e-12));
  CHECK(r.summary.sample_mass == Approx(900.0 * sphere_volume(6 * kA)).epsilon(1e-12));
  CHECK(r.summary.particle_density ==
        Approx(900.0 / bulk_solid_fraction(sc.sample, p)).epsilon(1e-14));
  CHECK(r.fragments.m0 == Approx(r.summary.sample_mass).epsilon(1e-12));
}
