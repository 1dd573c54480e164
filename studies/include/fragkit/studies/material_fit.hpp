// Inverse calibration: the micro-parameters that give a scene's lattice a material's
// Young's modulus E, Poisson ratio nu and bulk density, found with the virtual uniaxial test
// of calibration.hpp run elastically (no breaking) at small strain.
//
// E is linear in the beam moduli (E_b and G_b scaled together keep every beam's shape and
// Phi, so every stress scales with them): one rescale. nu depends only on the beams' shear
// to axial stiffness ratio, set by one knob, and falls monotonically as the knob grows:
// the Timoshenko shear coefficient kappa (beam.law = "timoshenko", Phi = 12 EI/(kappa G A l0^2))
// or the beam diameter ratio (either law). The knob is bracketed over its range, whose two
// ends give the range of nu the lattice reaches, and nu(knob) is solved by false position
// in log(knob). The particle density is the bulk density over the solid fraction of the
// scene's sphere (its mass is then rho_bulk pi D^3/6).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fragkit/sim/scene.hpp"
#include "fragkit/studies/calibration.hpp"

namespace fragkit::sim {

/// The material to match.
struct MaterialTarget {
  double youngs_modulus = 0;  ///< E [Pa] (--target-youngs)
  double poisson_ratio = 0;   ///< nu [1] (--target-poisson)
  std::optional<double>
      bulk_density;  ///< rho of the sphere [kg/m^3] (--target-density); absent: density kept

  /// Throws fragkit::Error (parameter) naming the option, its value and the allowed range.
  void validate() const;
};

/// The micro-parameter that sets nu.
enum class ShearKnob { shear_coefficient, diameter_ratio };
/// "shear_coefficient" / "diameter_ratio".
std::string to_string(ShearKnob k);
/// Parses the above; throws fragkit::Error (parameter) naming `option`.
ShearKnob shear_knob_from_string(const std::string& s, const std::string& option = "--shear-knob");

/// How the search runs.
struct MaterialFitParams {
  ShearKnob knob = ShearKnob::shear_coefficient;
  /// knob range searched; 0 = the knob's default: kappa in [0.01, 100] (at 100 the beams are
  /// nearly Euler-Bernoulli), diameter ratio in [0.2, 1.5]
  double knob_min = 0, knob_max = 0;
  double poisson_tolerance = 0.002;  ///< stop when |nu - target| is below this [1]
  int max_iterations = 12;           ///< false-position steps after the bracket
  int verify_packings = 3;  ///< packings (seeds seed, seed+1, ...) of the final check, >= 1
  CalibrationParams test;   ///< the virtual test (mode, block size, rate); set elastic by the fit

  void validate() const;
};

/// One virtual test of the search.
struct MaterialTrial {
  double knob = 0;            ///< knob value [1]
  double beam_modulus = 0;    ///< E_b [Pa]
  double youngs_modulus = 0;  ///< E measured [Pa]
  double poisson_ratio = 0;   ///< nu measured [1]
  std::uint64_t seed = 0;     ///< packing seed of the block
  double wall_seconds = 0;    ///< cost of this test [s]
};

/// What the fit found.
struct MaterialFit {
  Scene scene;  ///< the input scene with the fitted micro-parameters
  MaterialTarget target;
  ShearKnob knob = ShearKnob::shear_coefficient;
  double knob_value = 0;                    ///< fitted kappa or diameter ratio [1]
  double knob_min = 0, knob_max = 0;        ///< range searched [1]
  double poisson_min = 0, poisson_max = 0;  ///< nu at the two ends of the range [1]
  bool poisson_reachable = true;            ///< target nu inside [poisson_min, poisson_max]
  double youngs_modulus = 0, youngs_modulus_sd = 0;  ///< E over the verify packings: mean, sd [Pa]
  double poisson_ratio = 0, poisson_ratio_sd = 0;    ///< nu over the verify packings: mean, sd [1]
  int verify_packings = 0;                           ///< packings of the final check
  double fit_se_youngs = 0, fit_se_poisson = 0;      ///< largest slope standard error of the tests
  double sphere_solid_fraction = 0;                  ///< solid fraction of the scene's sphere [1]
  double particle_density = 0;                       ///< sample.density set [kg/m^3]
  double bulk_density = 0;                           ///< sphere mass / (pi D^3/6) with it [kg/m^3]
  std::vector<MaterialTrial> trials;                 ///< every virtual test, in order
  double wall_seconds = 0;                           ///< total wall time [s]
};

/// Runs the search on `scene` (its packing kind, bond rule, contacts and thresholds are
/// kept; the tests are elastic). Throws fragkit::Error (parameter) for bad targets or params.
MaterialFit fit_material(const Scene& scene, const MaterialTarget& target,
                         const MaterialFitParams& params);

/// A summary a person reads (Markdown): targets, achieved values with errors, reachable nu,
/// the micro-parameters, every trial and the cost. Says so plainly when nu is out of reach.
std::string material_fit_report(const MaterialFit& f, const std::string& command);

/// The fitted micro-parameters as a TOML scene fragment ([sample] density, [beam] keys), with
/// the command and the achieved values as comments.
std::string material_fit_fragment(const MaterialFit& f, const std::string& command);

}  // namespace fragkit::sim
