// Inverse calibration (material_fit.hpp): a target measured by a forward test is found
// again, an unreachable nu is reported with the reachable range and the closest value, the
// bulk density comes out as asked, and bad targets are refused naming the option.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <string>

#include "fragkit/error.hpp"
#include "fragkit/sim/packer.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/studies/calibration.hpp"
#include "fragkit/studies/material_fit.hpp"

using namespace fragkit::sim;

namespace {

// A small default sphere (cheap to pack) and a small block: seconds per virtual test.
Scene small_scene() {
  Scene sc = default_scene();
  sc.sample.target_particles = 300;
  sc.integration.threads = 1;
  sc.output.progress = false;
  return sc;
}

MaterialFitParams small_fit() {
  MaterialFitParams p;
  p.test.width_diameters = 5;
  p.test.records = 60;
  p.verify_packings = 1;  // the packing of the forward test: the search must find its knob again
  return p;
}

}  // namespace

TEST_CASE("Material fit: E and nu of a forward test with Timoshenko kappa = 0.3 are found again",
          "[sim][calibration]") {
  // forward: the elastic test the fit runs, at kappa 0.3 and E_b 2 GPa
  Scene fwd = small_scene();
  fwd.beam.law = "timoshenko";
  fwd.beam.shear_coefficient = 0.3;
  fwd.beam.youngs_modulus = 2e9;
  fwd.beam.shear_modulus = 2e9 / 2.6;
  MaterialFitParams p = small_fit();
  MaterialTarget t;
  {
    Scene el = fwd;
    el.breaking.threshold_strain = 1.0;
    el.breaking.threshold_bending_deg = 360.0;
    el.healing.healing_time.reset();
    CalibrationParams tp = p.test;
    tp.max_strain = 0.004;
    tp.fit_fraction = 1.0;
    const double d = scene_mean_diameter(el);
    const CalibrationResult r = calibrate_sample(el, calibration_block(el, tp, d), tp);
    t.youngs_modulus = r.youngs_modulus;
    t.poisson_ratio = r.poisson_ratio;
  }
  // start from the default scene's beams (G_b/E_b = 1/2.6 as forward)
  const MaterialFit f = fit_material(small_scene(), t, p);
  INFO("target E " << t.youngs_modulus << " nu " << t.poisson_ratio << "; found E "
                   << f.youngs_modulus << " nu " << f.poisson_ratio << " kappa " << f.knob_value
                   << " E_b " << f.scene.beam.youngs_modulus << " after " << f.trials.size()
                   << " tests");
  CHECK(f.poisson_reachable);
  CHECK(f.poisson_min < t.poisson_ratio);
  CHECK(f.poisson_max > t.poisson_ratio);
  CHECK(std::abs(f.poisson_ratio - t.poisson_ratio) <= p.poisson_tolerance);
  CHECK(f.youngs_modulus == Approx(t.youngs_modulus).epsilon(0.005));
  // the micro-parameters themselves: kappa to the precision nu fixes it, E_b to E's
  CHECK(f.knob_value == Approx(0.3).epsilon(0.15));
  CHECK(f.scene.beam.youngs_modulus == Approx(2e9).epsilon(0.02));
  CHECK(f.scene.beam.law == "timoshenko");
  const Scene start = small_scene();  // G_b / E_b kept from the scene the fit starts from
  CHECK(f.scene.beam.shear_modulus / f.scene.beam.youngs_modulus ==
        Approx(start.beam.shear_modulus / start.beam.youngs_modulus).epsilon(1e-12));
  CHECK(f.trials.size() >= 3);
  // the fragment reads back as a scene with these values
  const std::string frag = material_fit_fragment(f, "test");
  const Scene back = parse_scene(frag, "fragment.toml");
  CHECK(back.beam.law == "timoshenko");
  CHECK(back.beam.shear_coefficient == Approx(f.knob_value).epsilon(1e-5));
  CHECK(back.beam.youngs_modulus == Approx(f.scene.beam.youngs_modulus).epsilon(1e-5));
  CHECK(back.sample.bonding == f.scene.sample.bonding);
  CHECK(back.sample.touching_gap == Approx(f.scene.sample.touching_gap).epsilon(1e-5));
  // no density target: the particles' density, said to be one
  CHECK(back.sample.density_kind == DensityKind::particle);
  CHECK(back.sample.density == Approx(f.particle_density).epsilon(1e-5));
}

TEST_CASE("Material fit: an unreachable nu gives the range, the closest value and says so",
          "[sim][calibration]") {
  MaterialTarget t;
  t.youngs_modulus = 1.3e9;
  t.poisson_ratio = 0.45;
  t.bulk_density = 900.0;
  Scene all_edges = small_scene();
  all_edges.sample.bonding = BondingRule::delaunay;  // every Delaunay edge up to 1.5 x (r_i + r_j)
  const MaterialFit f = fit_material(all_edges, t, small_fit());
  CHECK_FALSE(f.poisson_reachable);
  CHECK(f.poisson_max < 0.3);         // such lattices top out near 0.25
  CHECK(f.knob_value == f.knob_min);  // the end of the range with the highest nu
  // after the E rescale nu moves by the Hertz contacts' share only (they do not scale)
  CHECK(f.poisson_ratio == Approx(f.poisson_max).margin(0.002));
  CHECK(f.youngs_modulus == Approx(1.3e9).epsilon(0.005));
  const std::string md = material_fit_report(f, "fragsim calibrate --target-poisson 0.45");
  CHECK_THAT(md, Catch::Contains("Target nu = 0.45 is out of reach") &&
                     Catch::Contains("this lattice reaches nu = ") &&
                     Catch::Contains("Used the closest"));
  CHECK_THAT(material_fit_fragment(f, "x"), Catch::Contains("out of reach"));
  // the bulk density: sphere mass / (pi D^3 / 6) with the particle density written
  Scene sc = f.scene;
  const Packing sphere = load_sample(sc.sample);
  double mass = 0;
  for (double r : sphere.radius)
    mass += sc.sample.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double d = sc.sample.sphere_diameter;
  CHECK(mass / (std::numbers::pi * d * d * d / 6.0) == Approx(900.0).epsilon(1e-12));
  CHECK(f.bulk_density == Approx(900.0).epsilon(1e-12));
}

TEST_CASE("Material fit: touching bonds reach a higher nu than all Delaunay edges",
          "[sim][calibration]") {
  // Fewer bonds per particle (about 5.4 against 12): as kappa -> 0 the network loses its
  // transverse stiffness and nu rises towards that of a central-force network.
  MaterialTarget t;
  t.youngs_modulus = 1.3e9;
  t.poisson_ratio = 0.49;
  Scene touching = small_scene();
  touching.sample.bonding = BondingRule::touching;
  Scene all_edges = small_scene();
  all_edges.sample.bonding = BondingRule::delaunay;
  MaterialFitParams p = small_fit();
  p.max_iterations = 0;  // the range only
  const MaterialFit a = fit_material(touching, t, p);
  const MaterialFit b = fit_material(all_edges, t, p);
  INFO("nu range touching " << a.poisson_min << " .. " << a.poisson_max << ", all edges "
                            << b.poisson_min << " .. " << b.poisson_max);
  CHECK(a.poisson_max > 0.35);
  CHECK(b.poisson_max < 0.3);
  CHECK(a.poisson_max > b.poisson_max + 0.1);
}

TEST_CASE("Material fit: bad targets and search options are refused naming the option",
          "[sim][calibration]") {
  auto message = [](MaterialTarget t, MaterialFitParams p = {}) {
    try {
      fit_material(small_scene(), t, p);
    } catch (const fragkit::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  MaterialTarget t;
  t.youngs_modulus = -1;
  t.poisson_ratio = 0.2;
  CHECK_THAT(message(t), Catch::Contains("--target-youngs") && Catch::Contains("= -1") &&
                             Catch::Contains("youngs_modulus > 0"));
  t.youngs_modulus = 1e9;
  t.poisson_ratio = 0.5;
  CHECK_THAT(message(t),
             Catch::Contains("--target-poisson") && Catch::Contains("-1 < poisson_ratio < 0.5"));
  t.poisson_ratio = 0.2;
  t.bulk_density = 0.0;
  CHECK_THAT(message(t),
             Catch::Contains("--target-density") && Catch::Contains("bulk_density > 0"));
  t.bulk_density.reset();
  MaterialFitParams p;
  p.knob_min = 5;
  p.knob_max = 1;
  CHECK_THAT(message(t, p),
             Catch::Contains("--knob-min") && Catch::Contains("knob_min < knob_max"));
  p = {};
  p.verify_packings = 0;
  CHECK_THAT(message(t, p), Catch::Contains("--verify-packings"));
  CHECK_THROWS_WITH(shear_knob_from_string("kappa"),
                    Catch::Contains("--shear-knob") && Catch::Contains("kappa"));
}
