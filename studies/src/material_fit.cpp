// Inverse calibration (material_fit.hpp): bracket and false-position search of the shear
// knob for nu, one rescale of the beam moduli for E, the density from the sphere's solid
// fraction, a check on several packings, the report and the TOML fragment.
#include "fragkit/studies/material_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>

#include "fragkit/error.hpp"
#include "fragkit/sim/packer.hpp"
#include "fragkit/sim/sample_density.hpp"

namespace fragkit::sim {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void require(bool ok, const char* owner, const char* field, const char* option, double value,
             const std::string& rule) {
  // value as typed: the shortest text that reads back to it (0.7, not 0.69999999999999996)
  if (!ok)
    throw Error::parameter(owner, fmt::format("{} ({})", field, option), fmt::format("{}", value),
                           rule);
}

// The scene with the knob set.
void set_knob(Scene& sc, ShearKnob knob, double value) {
  if (knob == ShearKnob::shear_coefficient) {
    sc.beam.law = "timoshenko";
    sc.beam.shear_coefficient = value;
  } else {
    sc.beam.diameter_ratio = value;
  }
}

}  // namespace

std::string to_string(ShearKnob k) {
  return k == ShearKnob::shear_coefficient ? "shear_coefficient" : "diameter_ratio";
}

ShearKnob shear_knob_from_string(const std::string& s, const std::string& option) {
  if (s == "shear_coefficient") return ShearKnob::shear_coefficient;
  if (s == "diameter_ratio") return ShearKnob::diameter_ratio;
  throw Error::parameter("MaterialFitParams", fmt::format("knob ({})", option), s,
                         "shear_coefficient (Timoshenko kappa) or diameter_ratio");
}

void MaterialTarget::validate() const {
  constexpr const char* kOwner = "MaterialTarget";
  require(youngs_modulus > 0 && std::isfinite(youngs_modulus), kOwner, "youngs_modulus",
          "--target-youngs", youngs_modulus, "youngs_modulus > 0 [Pa], finite");
  require(poisson_ratio > -1 && poisson_ratio < 0.5, kOwner, "poisson_ratio", "--target-poisson",
          poisson_ratio, "-1 < poisson_ratio < 0.5");
  if (bulk_density)
    require(*bulk_density > 0 && std::isfinite(*bulk_density), kOwner, "bulk_density",
            "--target-density", *bulk_density, "bulk_density > 0 [kg/m^3], finite");
}

void MaterialFitParams::validate() const {
  constexpr const char* kOwner = "MaterialFitParams";
  const double hi = knob == ShearKnob::shear_coefficient ? 1000.0 : 2.0;
  require(knob_min >= 0 && knob_min <= hi, kOwner, "knob_min", "--knob-min", knob_min,
          fmt::format("0 <= knob_min <= {} (0 = default)", hi));
  require(knob_max >= 0 && knob_max <= hi, kOwner, "knob_max", "--knob-max", knob_max,
          fmt::format("0 <= knob_max <= {} (0 = default)", hi));
  require(poisson_tolerance > 0 && poisson_tolerance < 0.1, kOwner, "poisson_tolerance",
          "--poisson-tolerance", poisson_tolerance, "0 < poisson_tolerance < 0.1");
  require(max_iterations >= 0 && max_iterations <= 100, kOwner, "max_iterations",
          "--max-iterations", max_iterations, "0 <= max_iterations <= 100");
  require(verify_packings >= 1 && verify_packings <= 20, kOwner, "verify_packings",
          "--verify-packings", verify_packings, "1 <= verify_packings <= 20");
  test.validate();
}

namespace {

// The scene with the particles' density stated (particle density kind, progress off), the
// sphere's solid fraction and densities into fit, and the sphere's mean particle diameter [m]
// (the sphere fixes the block's particle size and, for a bulk density, the solid fraction).
Scene particle_density_scene(const Scene& scene_in, const MaterialTarget& target, MaterialFit& fit,
                             double& mean_diameter) {
  Scene scene = scene_in;
  scene.output.progress = false;
  const Packing sphere = load_sample(scene.sample, nullptr, scene.integration.threads);
  double dsum = 0, vsum = 0;
  for (double r : sphere.radius) {
    dsum += 2 * r;
    vsum += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  mean_diameter = dsum / static_cast<double>(sphere.size());
  const double dia = scene.sample.sphere_diameter;
  fit.sphere_solid_fraction = vsum / (std::numbers::pi * dia * dia * dia / 6.0);
  // from here on the scene states the particles' density, whichever kind it was given in
  scene.sample.density = target.bulk_density ? *target.bulk_density / fit.sphere_solid_fraction
                                             : particle_density(scene.sample, sphere);
  scene.sample.density_kind = DensityKind::particle;
  fit.particle_density = scene.sample.density;
  fit.bulk_density = scene.sample.density * vsum / (std::numbers::pi * dia * dia * dia / 6.0);
  return scene;
}

// Mean and sample standard deviation of E and nu over the verification trials into fit (the
// fits' own standard errors for a single trial).
void average_trials(const std::vector<MaterialTrial>& v, MaterialFit& fit) {
  const double n = static_cast<double>(v.size());
  double me = 0, mn = 0;
  for (const auto& t : v) me += t.youngs_modulus / n, mn += t.poisson_ratio / n;
  double se = 0, sn = 0;
  for (const auto& t : v) {
    se += (t.youngs_modulus - me) * (t.youngs_modulus - me);
    sn += (t.poisson_ratio - mn) * (t.poisson_ratio - mn);
  }
  fit.youngs_modulus = me;
  fit.poisson_ratio = mn;
  fit.youngs_modulus_sd = v.size() > 1 ? std::sqrt(se / (n - 1)) : fit.fit_se_youngs;
  fit.poisson_ratio_sd = v.size() > 1 ? std::sqrt(sn / (n - 1)) : fit.fit_se_poisson;
}

}  // namespace

MaterialFit fit_material(const Scene& scene_in, const MaterialTarget& target,
                         const MaterialFitParams& params_in) {
  target.validate();
  MaterialFitParams params = params_in;
  const bool kappa = params.knob == ShearKnob::shear_coefficient;
  if (params.knob_min == 0) params.knob_min = kappa ? 0.01 : 0.2;
  if (params.knob_max == 0) params.knob_max = kappa ? 100.0 : 1.5;
  params.validate();
  if (!(params.knob_min < params.knob_max))
    throw Error::parameter("MaterialFitParams", "knob_min (--knob-min)", params.knob_min,
                           fmt::format("0 < knob_min < knob_max = {}", params.knob_max));
  const auto t0 = std::chrono::steady_clock::now();

  MaterialFit fit;
  fit.target = target;
  fit.knob = params.knob;
  fit.knob_min = params.knob_min;
  fit.knob_max = params.knob_max;

  double mean_diameter = 0;
  const Scene scene = particle_density_scene(scene_in, target, fit, mean_diameter);

  // Elastic test: no breaking, no healing, small strain, E and nu fitted over all of it.
  Scene test_scene = scene;
  test_scene.breaking.threshold_strain = 1.0;
  test_scene.breaking.threshold_bending_deg = 360.0;
  test_scene.breaking.weibull_shape = 0.0;
  test_scene.healing.healing_time.reset();
  CalibrationParams tp = params.test;
  tp.max_strain = std::min(tp.max_strain, 0.004);
  tp.fit_fraction = 1.0;
  tp.failure_drop = 0.5;

  std::map<std::uint64_t, Packing> blocks;  // one block per packing seed, reused
  const double eb0 = scene.beam.youngs_modulus, gb0 = scene.beam.shear_modulus;
  auto run = [&](double knob, double scale, std::uint64_t seed) {
    const auto t1 = std::chrono::steady_clock::now();
    Scene sc = test_scene;
    set_knob(sc, params.knob, knob);
    sc.beam.youngs_modulus = eb0 * scale;  // E_b and G_b together: Phi and the beams' shape kept
    sc.beam.shear_modulus = gb0 * scale;
    sc.sample.seed = seed;
    auto it = blocks.find(seed);
    if (it == blocks.end())
      it = blocks.emplace(seed, calibration_block(sc, tp, mean_diameter)).first;
    const CalibrationResult r = calibrate_sample(sc, it->second, tp);
    MaterialTrial t;
    t.knob = knob;
    t.beam_modulus = sc.beam.youngs_modulus;
    t.youngs_modulus = r.youngs_modulus;
    t.poisson_ratio = r.poisson_ratio;
    t.seed = seed;
    t.wall_seconds = seconds_since(t1);
    fit.trials.push_back(t);
    fit.fit_se_youngs = std::max(fit.fit_se_youngs, r.youngs_modulus_se);
    fit.fit_se_poisson = std::max(fit.fit_se_poisson, r.poisson_ratio_se);
    return t;
  };

  // Bracket: nu falls as the knob grows (stiffer shear), so the low end gives the highest nu.
  const std::uint64_t seed = scene.sample.seed;
  const MaterialTrial lo = run(params.knob_min, 1.0, seed);
  const MaterialTrial hi = run(params.knob_max, 1.0, seed);
  fit.poisson_max = lo.poisson_ratio;
  fit.poisson_min = hi.poisson_ratio;
  const double tol = params.poisson_tolerance;
  MaterialTrial best = std::abs(lo.poisson_ratio - target.poisson_ratio) <=
                               std::abs(hi.poisson_ratio - target.poisson_ratio)
                           ? lo
                           : hi;
  if (target.poisson_ratio > fit.poisson_max || target.poisson_ratio < fit.poisson_min) {
    fit.poisson_reachable = false;
  } else if (std::abs(best.poisson_ratio - target.poisson_ratio) > tol) {
    // false position (Illinois) in log(knob) on f = nu - target: f(a) >= 0 >= f(b)
    double a = std::log(lo.knob), fa = lo.poisson_ratio - target.poisson_ratio;
    double b = std::log(hi.knob), fb = hi.poisson_ratio - target.poisson_ratio;
    int side = 0;
    for (int it = 0; it < params.max_iterations; ++it) {
      const double x = (a * fb - b * fa) / (fb - fa);
      const MaterialTrial t = run(std::exp(x), 1.0, seed);
      const double fx = t.poisson_ratio - target.poisson_ratio;
      if (std::abs(fx) < std::abs(best.poisson_ratio - target.poisson_ratio)) best = t;
      if (std::abs(fx) <= tol) break;
      if (fx > 0) {
        a = x, fa = fx;
        if (side == 1) fb *= 0.5;
        side = 1;
      } else {
        b = x, fb = fx;
        if (side == -1) fa *= 0.5;
        side = -1;
      }
    }
  }
  fit.knob_value = best.knob;
  fit.verify_packings = params.verify_packings;

  // E is linear in the beam moduli: rescale, then check on verify_packings packings (and
  // rescale once more if the contacts' share left E more than 0.5 % off).
  double scale = target.youngs_modulus / best.youngs_modulus;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<MaterialTrial> v;
    for (int k = 0; k < params.verify_packings; ++k)
      v.push_back(run(fit.knob_value, scale, seed + k));
    average_trials(v, fit);
    const double me = fit.youngs_modulus;
    if (std::abs(me - target.youngs_modulus) <= 0.005 * target.youngs_modulus) break;
    if (pass == 0) scale *= target.youngs_modulus / me;
  }
  fit.scene = scene;
  set_knob(fit.scene, params.knob, fit.knob_value);
  fit.scene.beam.youngs_modulus = eb0 * scale;
  fit.scene.beam.shear_modulus = gb0 * scale;
  fit.scene.output.progress = scene_in.output.progress;
  fit.wall_seconds = seconds_since(t0);
  return fit;
}

namespace {
std::string knob_key(ShearKnob k) {
  return k == ShearKnob::shear_coefficient ? "beam.shear_coefficient" : "beam.diameter_ratio";
}

std::string reach_sentence(const MaterialFit& f) {
  return fmt::format("this lattice reaches nu = {:.4f} ... {:.4f} with {} in [{:.4g}, {:.4g}]",
                     f.poisson_min, f.poisson_max, knob_key(f.knob), f.knob_min, f.knob_max);
}
}  // namespace

std::string material_fit_report(const MaterialFit& f, const std::string& command) {
  std::string o = "# Inverse calibration\n\n";
  o += fmt::format("`{}`\n\n", command);
  if (!f.poisson_reachable)
    o += fmt::format(
        "**Target nu = {} is out of reach**: {}. Used the closest, nu = {:.4f} at {} = {:.4g}.\n\n",
        f.target.poisson_ratio, reach_sentence(f), f.poisson_ratio, knob_key(f.knob), f.knob_value);
  o += "| quantity | target | achieved |\n|---|---|---|\n";
  o += fmt::format(
      "| Young's modulus E | {:.4g} Pa | {:.4g} Pa ± {:.2g} (sd over {} packings; fit s.e. <= "
      "{:.2g}) |\n",
      f.target.youngs_modulus, f.youngs_modulus, f.youngs_modulus_sd, f.verify_packings,
      f.fit_se_youngs);
  o += fmt::format(
      "| Poisson ratio nu | {} | {:.4f} ± {:.2g} (sd over packings; fit s.e. <= {:.2g}) |\n",
      f.target.poisson_ratio, f.poisson_ratio, f.poisson_ratio_sd, f.fit_se_poisson);
  if (f.target.bulk_density)
    o += fmt::format("| bulk density (sphere mass / (pi D^3/6)) | {} kg/m^3 | {:.6g} kg/m^3 |\n",
                     *f.target.bulk_density, f.bulk_density);
  o += fmt::format("\nReachable: {}.\n\n", reach_sentence(f));
  o += "| micro-parameter | value |\n|---|---|\n";
  o += fmt::format("| beam.law | {} |\n", f.scene.beam.law);
  o += fmt::format("| beam.youngs_modulus E_b | {:.6g} Pa |\n", f.scene.beam.youngs_modulus);
  o += fmt::format("| beam.shear_modulus G_b | {:.6g} Pa |\n", f.scene.beam.shear_modulus);
  o += fmt::format("| {} | {:.6g} |\n", knob_key(f.knob), f.knob_value);
  o +=
      fmt::format("| sample.density (particles) | {:.6g} kg/m^3 (sphere solid fraction {:.4f}) |\n",
                  f.particle_density, f.sphere_solid_fraction);
  o += "\n| trial | knob | E_b [Pa] | seed | E [Pa] | nu | wall [s] "
       "|\n|---|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < f.trials.size(); ++k) {
    const MaterialTrial& t = f.trials[k];
    o += fmt::format("| {} | {:.5g} | {:.5g} | {} | {:.5g} | {:.4f} | {:.2f} |\n", k + 1, t.knob,
                     t.beam_modulus, t.seed, t.youngs_modulus, t.poisson_ratio, t.wall_seconds);
  }
  o += fmt::format("\nCost: {} virtual tests, {:.1f} s wall.\n", f.trials.size(), f.wall_seconds);
  return o;
}

std::string material_fit_fragment(const MaterialFit& f, const std::string& command) {
  std::string o;
  o += fmt::format("# Lattice micro-parameters for E = {:.4g} Pa, nu = {}", f.target.youngs_modulus,
                   f.target.poisson_ratio);
  if (f.target.bulk_density) o += fmt::format(", bulk density {} kg/m^3", *f.target.bulk_density);
  o += fmt::format("\n# from: {}\n", command);
  o +=
      fmt::format("# achieved: E = {:.4g} +- {:.2g} Pa, nu = {:.4f} +- {:.2g} (sd over packings)\n",
                  f.youngs_modulus, f.youngs_modulus_sd, f.poisson_ratio, f.poisson_ratio_sd);
  if (!f.poisson_reachable)
    o += fmt::format("# target nu = {} is out of reach: {}; the closest is used\n",
                     f.target.poisson_ratio, reach_sentence(f));
  o += "\n[sample]\n";
  if (f.target.bulk_density)  // bulk: the same sphere density at any N and packing
    o += fmt::format(
        "density_kind = \"bulk\"\ndensity = {:.6g}  # the sphere's bulk density [kg/m^3]; "
        "particles {:.6g} kg/m^3 at this sphere's solid fraction {:.4f}",
        *f.target.bulk_density, f.particle_density, f.sphere_solid_fraction);
  else
    o += fmt::format("density_kind = \"particle\"\ndensity = {:.6g}  # particle density [kg/m^3]",
                     f.particle_density);
  // The bonding rule is part of the lattice: E and nu were measured with it.
  if (f.scene.sample.bonding == BondingRule::touching)
    o += fmt::format(
        "\nbonding = \"touching\"\ntouching_gap = {:.6g}  # beams where l0/(r_i + r_j) - 1 < this",
        f.scene.sample.touching_gap);
  else
    o += fmt::format(
        "\nbonding = \"delaunay\"\nbond_length_factor = {:.6g}  # Delaunay edges up to this x (r_i "
        "+ r_j)",
        f.scene.sample.bond_length_factor);
  o += "\n\n[beam]\n";
  o += fmt::format("law = \"{}\"\n", f.scene.beam.law);
  o += fmt::format("youngs_modulus = {:.6g}\n", f.scene.beam.youngs_modulus);
  o += fmt::format("shear_modulus = {:.6g}\n", f.scene.beam.shear_modulus);
  o += fmt::format("diameter_ratio = {:.6g}\n", f.scene.beam.diameter_ratio);
  if (f.scene.beam.law == "timoshenko")
    o += fmt::format("shear_coefficient = {:.6g}\n", f.scene.beam.shear_coefficient);
  return o;
}

}  // namespace fragkit::sim
