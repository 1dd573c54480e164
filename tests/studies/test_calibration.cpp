// Calibration (virtual uniaxial test): exact answers of a simple cubic lattice block with
// beams along the three axes only, loaded along a lattice axis, and the refused options.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "fragkit/error.hpp"
#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/contact.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/studies/calibration.hpp"

using namespace fragkit::sim;

namespace {

constexpr double kR = 1e-4;      // particle radius [m]
constexpr double kA = 2.0 * kR;  // lattice spacing = touching distance [m]

// nx x ny x nz simple cubic lattice of equal spheres (spacing a = 2r), beams between
// nearest neighbours along x, y and z only, bottom layer 1 cm above the wall.
Packing cubic_block(int nx, int ny, int nz) {
  Packing p;
  auto id = [&](int i, int j, int k) { return (k * ny + j) * nx + i; };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        p.position.push_back({i * kA, j * kA, 1e-2 + k * kA});
        p.radius.push_back(kR);
      }
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (i + 1 < nx) p.bonds.push_back({id(i, j, k), id(i + 1, j, k)});
        if (j + 1 < ny) p.bonds.push_back({id(i, j, k), id(i, j + 1, k)});
        if (k + 1 < nz) p.bonds.push_back({id(i, j, k), id(i, j, k + 1)});
      }
  return p;
}

Scene lattice_scene(double eps_th = 1e3) {
  Scene s;
  s.breaking.threshold_strain = eps_th;
  s.breaking.threshold_bending_deg = 200.0;  // pure stretching: no bending in this test anyway
  s.integration.threads = 1;
  return s;
}

// E_macro = E_b A_b / a^2 for the cubic lattice: each column of beams in series carries
// E_b A_b eps over a cross-section a^2; A_b = pi d_b^2/4 with d_b = ratio (r_i + r_j)
// (beam.hpp beam_stiffness).
double lattice_modulus(const Scene& s) {
  const double db = s.beam.diameter_ratio * 2.0 * kR;
  return s.beam.youngs_modulus * std::numbers::pi * db * db / 4.0 / (kA * kA);
}

CalibrationParams small_strain(LoadingMode mode, double max_strain) {
  CalibrationParams p;
  p.mode = mode;
  p.max_strain = max_strain;
  p.fit_fraction = 1.0;
  p.records = 50;
  return p;
}

}  // namespace

TEST_CASE("Calibration: cubic lattice in tension has E = E_b A_b / a^2 and nu = 0",
          "[sim][calibration]") {
  const Scene sc = lattice_scene();
  const Packing block = cubic_block(3, 3, 10);
  const CalibrationResult r = calibrate_sample(sc, block, small_strain(LoadingMode::tension, 2e-3));
  const double e_exact = lattice_modulus(sc);
  // geometry: 3 x 3 columns of pitch a, grips of 2 layers: 7 beams in series between them
  CHECK(r.area == Approx(9 * kA * kA).epsilon(1e-12));
  CHECK(r.gauge_length == Approx(7 * kA).epsilon(1e-12));
  CHECK(r.grip_particles == 36);
  // quasi-static: measured 3e-5 off the static answer, kinetic/elastic 2.5e-6
  CHECK(r.youngs_modulus == Approx(e_exact).epsilon(1e-4));  // interior (Love-Weber) stress
  CHECK(r.youngs_modulus_boundary == Approx(e_exact).epsilon(1e-4));  // grip force / area
  CHECK(r.youngs_modulus_grip == Approx(e_exact).epsilon(1e-4));      // ... against grip strain
  // interior and grip stress agree along the curve, up to the residual oscillation: its
  // relative stress amplitude is about sqrt(kinetic / elastic) (measured 1.3e-4 at most)
  const double wobble = 2 * std::sqrt(r.kinetic_ratio_max);
  CHECK(wobble < 5e-3);
  for (const auto& p : r.curve)
    if (p.time > 2 * r.ramp_time) CHECK(p.stress_interior == Approx(p.stress).epsilon(wobble));
  CHECK(std::abs(r.poisson_ratio) < 1e-9);
  CHECK(r.kinetic_ratio_max < 1e-4);
  CHECK(r.grip_imbalance_at_peak < 1e-6);
  CHECK(std::abs(r.curve.back().strain) >= 2e-3);
  CHECK(r.steps > 0);
}

TEST_CASE("Calibration: E_macro scales linearly with the beam modulus and as diameter_ratio^2",
          "[sim][calibration]") {
  Scene sc = lattice_scene();
  sc.beam.youngs_modulus = 2.6e9;
  sc.beam.diameter_ratio = 0.8;
  const CalibrationResult r =
      calibrate_sample(sc, cubic_block(3, 3, 9), small_strain(LoadingMode::tension, 1e-3));
  CHECK(r.youngs_modulus == Approx(lattice_modulus(sc)).epsilon(1e-4));
}

TEST_CASE(
    "Calibration: compression follows beams + Hertz exactly, E equals tension's at small strain",
    "[sim][calibration]") {
  const Scene sc = lattice_scene();
  const Packing block = cubic_block(3, 3, 9);
  const CalibrationResult c =
      calibrate_sample(sc, block, small_strain(LoadingMode::compression, 2e-3));
  const CalibrationResult t = calibrate_sample(sc, block, small_strain(LoadingMode::tension, 2e-3));
  // Each column: beams and Hertz contacts (touching at rest) in series, shortening
  // delta = |eps| a per pair: sigma = (k_b delta + F_H(delta)) / a^2 (contact.hpp convention).
  const ContactLaw law = ContactLaw::from_scene(sc.contact, sc.wall);
  const double kb = lattice_modulus(sc) * kA;  // E_b A_b / a [N/m]
  int checked = 0;
  std::vector<double> fit_strain, fit_hertz;  // the Hertz part alone at the fitted records
  for (const auto& p : c.curve) {
    if (std::abs(p.strain) <= c.fit_max_strain && p.time > c.ramp_time) {
      fit_strain.push_back(p.strain_local);
      fit_hertz.push_back(-hertz_force(law.e_star_pair, kR / 2, -p.strain * kA) / (kA * kA));
    }
    if (p.time < 2 * c.ramp_time) continue;  // after the velocity ramp
    INFO("strain " << p.strain << ", t " << p.time << ", Hertz "
                   << hertz_force(law.e_star_pair, kR / 2, -p.strain * kA));
    const double delta = -p.strain * kA;
    const double expected = -(kb * delta + hertz_force(law.e_star_pair, kR / 2, delta)) / (kA * kA);
    CHECK(p.stress == Approx(expected).epsilon(2e-4));
    CHECK(p.stress_interior == Approx(expected).epsilon(2e-4));  // counts the Hertz part too
    ++checked;
  }
  CHECK(checked > 20);
  CHECK(c.strain_at_peak < 0);
  CHECK(std::abs(c.poisson_ratio) < 1e-9);
  // the beams respond alike in tension and compression: compression's E is tension's plus
  // the least-squares slope of the Hertz part over the same records (2 % at |eps| <= 2e-3)
  REQUIRE(fit_strain.size() == static_cast<std::size_t>(c.fit_points));
  double ms = 0, mh = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < fit_strain.size(); ++k)
    ms += fit_strain[k] / fit_strain.size(), mh += fit_hertz[k] / fit_strain.size();
  for (std::size_t k = 0; k < fit_strain.size(); ++k)
    sxx += (fit_strain[k] - ms) * (fit_strain[k] - ms),
        sxy += (fit_strain[k] - ms) * (fit_hertz[k] - mh);
  const double hertz_slope = sxy / sxx;
  CHECK(hertz_slope > 0.01 * t.youngs_modulus);
  CHECK(c.youngs_modulus == Approx(t.youngs_modulus + hertz_slope).epsilon(1e-4));
  CHECK(t.youngs_modulus == Approx(lattice_modulus(sc)).epsilon(1e-4));
}

TEST_CASE("Calibration: lattice strength is E_macro eps_th and scales with eps_th",
          "[sim][calibration]") {
  for (double eps_th : {0.005, 0.01}) {
    const Scene sc = lattice_scene(eps_th);
    CalibrationParams p;
    p.max_strain = 2 * eps_th;
    const CalibrationResult r = calibrate_sample(sc, cubic_block(3, 3, 8), p);
    const double e = lattice_modulus(sc);
    // peak = stress of the last step before the column beams reach eps_th (all at once)
    const double step_strain = r.strain_rate * r.time_step;
    INFO("eps_th " << eps_th << ", strain per step " << step_strain);
    CHECK(r.failed);
    // (1e-4: the quasi-static error, measured 1e-5)
    CHECK(r.strength <= e * eps_th * (1 + 1e-4));
    CHECK(r.strength >= e * (eps_th - 2 * step_strain) * (1 - 1e-4));
    CHECK(r.strain_at_peak == Approx(eps_th).epsilon(2 * step_strain / eps_th + 1e-4));
    CHECK(r.strength_interior <=
          r.strength * (1 + 1e-3));  // records may miss the last step before the break
    CHECK(r.strength_interior >= r.strength * (1 - 1e-2));
    CHECK(r.curve.back().broken > 0);
    CHECK(std::abs(r.curve.back().stress) < 0.5 * r.strength);
  }
}

TEST_CASE("Calibration: bad parameters are refused naming the option and the range",
          "[sim][calibration]") {
  const Scene sc = lattice_scene();
  const Packing block = cubic_block(3, 3, 8);
  auto message = [&](CalibrationParams p) {
    try {
      calibrate_sample(sc, block, p);
    } catch (const fragkit::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CalibrationParams p;
  p.strain_rate = -1;
  CHECK_THAT(message(p), Catch::Contains("strain_rate (--strain-rate) = -1") &&
                             Catch::Contains("strain_rate >= 0"));
  p = {};
  p.max_strain = 0;
  CHECK_THAT(message(p),
             Catch::Contains("--max-strain") && Catch::Contains("0 < max_strain <= 0.5"));
  p = {};
  p.local_damping = 1.5;
  CHECK_THAT(message(p), Catch::Contains("--damping") && Catch::Contains("0 <= local_damping < 1"));
  p = {};
  p.records = 3;
  CHECK_THAT(message(p), Catch::Contains("--records") && Catch::Contains("10 <= records"));
  p = {};
  p.grip_diameters = 20;  // 20 diameters of grip on a block of 8 diameters
  CHECK_THAT(message(p), Catch::Contains("--grip") && Catch::Contains("height / 4"));
  p = {};
  p.grip_diameters = 4;  // valid option, but this 8-layer block then has no free particles
  CHECK_THAT(message(p), Catch::Contains("free particles") && Catch::Contains("--grip"));
  CHECK_THROWS_WITH(loading_mode_from_string("shear"),
                    Catch::Contains("--mode") && Catch::Contains("shear") &&
                        Catch::Contains("tension or compression"));
  Scene file_scene = sc;
  file_scene.sample.packing_file = "some.txt";
  CHECK_THROWS_WITH(calibration_block(file_scene, CalibrationParams{}, 1e-4),
                    Catch::Contains("sample.packing_file") && Catch::Contains("some.txt"));
}

TEST_CASE("Calibration: the block builder makes a bonded block of the scene's packing kind",
          "[sim][calibration]") {
  Scene sc = default_scene();
  sc.integration.threads = 1;
  sc.sample.bonding = BondingRule::delaunay;  // all Delaunay edges up to 1.5 x (r_i + r_j)
  CalibrationParams p;
  p.width_diameters = 4;
  p.aspect_ratio = 2;
  const Packing b = calibration_block(sc, p, 2e-4);
  REQUIRE(b.size() > 50);
  double zmin = 1e9, zmax = -1e9, xmin = 1e9, xmax = -1e9, dsum = 0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    zmin = std::min(zmin, b.position[i][2] - b.radius[i]);
    zmax = std::max(zmax, b.position[i][2] + b.radius[i]);
    xmin = std::min(xmin, b.position[i][0] - b.radius[i]);
    xmax = std::max(xmax, b.position[i][0] + b.radius[i]);
    dsum += 2 * b.radius[i];
  }
  CHECK(dsum / b.size() == Approx(2e-4).epsilon(1e-12));  // scaled to the asked mean diameter
  CHECK(xmax - xmin <= 4 * 2e-4 * 1.02);                  // carved within the width
  CHECK(zmax - zmin <= 8 * 2e-4 * 1.02);                  // ... and the height
  CHECK(zmax - zmin > 8 * 2e-4 * 0.85);
  CHECK(zmin > (zmax - zmin) * 0.9);   // about one block height above the wall
  CHECK(b.coordination_number() > 6);  // Delaunay bonds (bulk ~12), fewer at the faces
  // the scene's bonding rule: no bond longer than bond_length_factor x (r_i + r_j)
  double worst = 0;
  for (const auto& [i, j] : b.bonds) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k)
      d2 += (b.position[j][k] - b.position[i][k]) * (b.position[j][k] - b.position[i][k]);
    worst = std::max(worst, std::sqrt(d2) / (b.radius[i] + b.radius[j]));
  }
  CHECK(worst <= sc.sample.bond_length_factor);
  CHECK(worst > 1.0);
  b.check("block");
  // bonding = touching: the same block, only the near-contacts bonded
  Scene st = sc;
  st.sample.bonding = BondingRule::touching;
  const Packing bt = calibration_block(st, p, 2e-4);
  CHECK(bt.position == b.position);
  CHECK(bt.bonds.size() < b.bonds.size());
  for (const auto& [i, j] : bt.bonds) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k)
      d2 += (bt.position[j][k] - bt.position[i][k]) * (bt.position[j][k] - bt.position[i][k]);
    CHECK(std::sqrt(d2) / (bt.radius[i] + bt.radius[j]) - 1 < st.sample.touching_gap + 1e-12);
  }
  CHECK(bt.origin.find("bonding touching, touching_gap 0.005") != std::string::npos);
  // same seed -> same block; another seed -> another one
  const Packing b2 = calibration_block(sc, p, 2e-4);
  CHECK(b2.position == b.position);
  sc.sample.seed = 2;
  CHECK(calibration_block(sc, p, 2e-4).position != b.position);
}

TEST_CASE("Calibration: the curve CSV has its header and one row per record",
          "[sim][calibration]") {
  const CalibrationResult r = calibrate_sample(lattice_scene(), cubic_block(3, 3, 8),
                                               small_strain(LoadingMode::tension, 5e-4));
  const std::filesystem::path dir = std::filesystem::path(FRAGKIT_TEST_TMP) / "calibration";
  std::filesystem::create_directories(dir);
  write_calibration_csv(r, (dir / "c.csv").string());
  std::ifstream f(dir / "c.csv");
  std::string line;
  std::getline(f, line);
  CHECK(line.rfind("strain,stress_Pa,strain_lateral,broken_beams", 0) == 0);
  std::size_t rows = 0;
  while (std::getline(f, line)) ++rows;
  CHECK(rows == r.curve.size());
  // a path below a regular file cannot be written
  CHECK_THROWS_WITH(write_calibration_csv(r, (dir / "c.csv" / "d.csv").string()),
                    Catch::Contains("d.csv"));
  const std::string md = calibration_report(r, "lattice");
  CHECK_THAT(md, Catch::Contains("Young's modulus") && Catch::Contains("Poisson") &&
                     Catch::Contains("steps"));
}

TEST_CASE("Calibration: a random block's E scales exactly with the moduli (self-similar test)",
          "[sim][calibration]") {
  // Scaling E_b, G_b and the contact modulus by s scales every stress by s and every time
  // by 1/sqrt(s) (time step included; the strain rate is scaled by sqrt(s) here, as the
  // automatic one would be): E must scale by s, whatever the rate (fast here, to be cheap).
  Scene sc = default_scene();
  // the Euler-Bernoulli lattice of the struct defaults: its automatic dt is set by the beams
  // (the calibrated default lattice is softer in shear, its dt by the Hertz estimate, which
  // does not scale as 1/sqrt(s))
  sc.beam = BeamParams{};
  sc.integration.threads = 1;
  sc.breaking.threshold_strain = 1e3;  // elastic
  sc.breaking.threshold_bending_deg = 200;
  CalibrationParams p;
  p.width_diameters = 4;
  p.max_strain = 2e-3;
  p.fit_fraction = 1.0;
  p.records = 40;
  p.strain_rate = 500;
  const Packing block = calibration_block(sc, p, 2e-4);
  const CalibrationResult a = calibrate_sample(sc, block, p);
  sc.beam.youngs_modulus *= 3;
  sc.beam.shear_modulus *= 3;
  sc.contact.youngs_modulus *= 3;
  p.strain_rate *= std::sqrt(3.0);
  const CalibrationResult b = calibrate_sample(sc, block, p);
  INFO("E " << a.youngs_modulus << " -> " << b.youngs_modulus << ", boundary "
            << a.youngs_modulus_boundary);
  CHECK(b.time_step == Approx(a.time_step / std::sqrt(3.0)).epsilon(1e-9));
  CHECK(b.youngs_modulus == Approx(3 * a.youngs_modulus).epsilon(1e-6));
  CHECK(b.youngs_modulus_boundary == Approx(3 * a.youngs_modulus_boundary).epsilon(1e-6));
  CHECK(b.poisson_ratio == Approx(a.poisson_ratio).epsilon(1e-6));
  CHECK(b.strength == Approx(3 * a.strength).epsilon(1e-6));
  // a random packing is stiffer inside than its bounding box suggests (surface layer)
  CHECK(a.youngs_modulus > a.youngs_modulus_boundary);
  CHECK(a.poisson_ratio > 0);
}

TEST_CASE("Calibration: default scene's bulk E does not depend on block size or strain rate",
          "[sim][calibration][slow]") {
  // The interior (Love-Weber) modulus is a bulk property: blocks 10 and 14 diameters wide and
  // half the strain rate must agree; the bounding-box modulus grows towards it with width.
  // (The default lattice bonds touching neighbours only: blocks 6 and 8 wide still differ by
  // 6 % in E and 0.026 in nu.)
  Scene sc = default_scene();
  CalibrationParams p;
  p.max_strain = 0.006;  // elastic part only: E and nu
  p.fit_fraction = 1.0;
  p.records = 100;
  const double d = scene_mean_diameter(sc);
  p.width_diameters = 10;
  const CalibrationResult small = calibrate_sample(sc, calibration_block(sc, p, d), p);
  p.width_diameters = 14;
  const Packing block8 = calibration_block(sc, p, d);
  const CalibrationResult big = calibrate_sample(sc, block8, p);
  CalibrationParams slow = p;
  slow.strain_rate = 0.5 * big.strain_rate;
  const CalibrationResult half = calibrate_sample(sc, block8, slow);
  INFO("E interior " << small.youngs_modulus << " " << big.youngs_modulus << " "
                     << half.youngs_modulus << ", boundary " << small.youngs_modulus_boundary << " "
                     << big.youngs_modulus_boundary);
  CHECK(big.youngs_modulus == Approx(small.youngs_modulus).epsilon(0.02));
  CHECK(half.youngs_modulus == Approx(big.youngs_modulus).epsilon(1e-3));  // measured 2.4e-5
  CHECK(big.youngs_modulus_boundary > small.youngs_modulus_boundary);
  CHECK(big.youngs_modulus > big.youngs_modulus_boundary);
  CHECK(big.poisson_ratio == Approx(small.poisson_ratio).margin(0.02));
  CHECK(big.kinetic_ratio_max < 1e-3);
}
