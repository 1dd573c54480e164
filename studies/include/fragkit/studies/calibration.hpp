// Calibration: a virtual uniaxial tension or compression test of a bonded block that gives
// the macroscopic Young's modulus E, Poisson ratio nu and strength of a scene's
// micro-parameters (beam and particle moduli, thresholds), so they can be set to match a
// material (polypropylene: E about 1.3 GPa, density 900 kg/m^3).
//
// Test: the bottom and top layers of the block (grips, grip_diameters thick) are rigid
// (inverse mass and inertia set to 0, no rotation, no lateral motion) and moved apart
// (tension) or together (compression) at +-strain_rate x gauge_length / 2 along z, after a
// linear velocity ramp; the lateral faces are free. The block stands one block height
// above the wall z = 0, so the wall never acts. Breaking (and healing) follow the scene
// (paper Eq. (1)). Quasi-static loading is helped by Cundall's local non-viscous damping
// on the free particles (Cundall & Strack-type "local damping", as in PFC and YADE's
// NewtonIntegrator): each step every velocity component changes by -alpha dt |F|/m sign(v)
// (F: that particle's force), which vanishes on a steady, force-free deformation.
//
// Measured per record: the axial stress as the mean of the axial forces on the two grips
// over the block's cross-section (bounding box of the particles' far sides), and as the
// Love-Weber average stress of an interior volume (one mean diameter in from the lateral
// faces, middle third of the gauge), free of the surface layer that makes the bounding box
// too large for a random packing; the axial strain from the grip displacement over the
// gauge length (distance of the innermost grip particle centres) and, away from the grips,
// as the slope of u_z against z of the particles in the middle half of the gauge; the
// lateral strain as the mean slope of u_x against x and u_y against y of the particles in
// the middle third. Least-squares slopes over the records after the ramp up to
// fit_fraction of the strain at peak: E = interior stress against local strain (also
// reported: grip stress against local and against grip strain); nu = -lateral against
// local axial strain. Strength = peak |grip stress| (checked every step) and peak
// |interior stress| (at the records).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"

namespace fragkit::sim {

/// Direction of the uniaxial loading.
enum class LoadingMode { tension, compression };

/// "tension" / "compression".
std::string to_string(LoadingMode m);
/// Parses "tension" or "compression"; throws fragkit::Error (parameter) naming `option`.
LoadingMode loading_mode_from_string(const std::string& s, const std::string& option = "--mode");

/// Parameters of the virtual test. Defaults give a quasi-static test of a block of about
/// 1200 particles in a few seconds.
struct CalibrationParams {
  LoadingMode mode = LoadingMode::tension;
  /// axial strain rate [1/s]; 0 = automatic: min(eps_th, max_strain) is reached after 50
  /// transit times of a wave at c = sqrt(E_b / density) along the gauge length
  double strain_rate = 0.0;
  double max_strain = 0.03;  ///< stop when |grip strain| reaches this [1]
  /// stop once the stress has fallen below this fraction of its peak after beams broke [1]
  double failure_drop = 0.5;
  /// block width and depth in mean particle diameters [1]. On the default scene the
  /// interior E of widths 8 and 12 agree within 0.1 %; widths 4 and 5 give 24 % and 8 % more.
  double width_diameters = 8.0;
  double aspect_ratio = 2.0;    ///< block height / width [1]
  double grip_diameters = 2.0;  ///< thickness of each grip layer in mean diameters [1]
  double local_damping = 0.3;   ///< Cundall local damping alpha, 0 <= alpha < 1 [1]
  /// grip velocity ramps up linearly over this many transit times L/c [1]
  double ramp_transit_times = 4.0;
  /// E and nu are fitted after the ramp up to this fraction of the strain at peak [1]
  double fit_fraction = 0.5;
  int records = 400;  ///< stress-strain points recorded up to max_strain
  /// mean particle diameter of the block [m]; 0 = that of the scene's sample (packed for it)
  double particle_diameter = 0.0;

  /// Throws fragkit::Error (parameter) naming the field, its command-line option, the value
  /// and the allowed range.
  void validate() const;
};

/// One recorded point of the test. Stresses are tension-positive [Pa], strains signed [1].
struct CalibrationPoint {
  double time = 0;             ///< simulated time [s]
  double strain = 0;           ///< grip displacement / gauge length [1]
  double strain_local = 0;     ///< slope of u_z(z) in the middle half of the gauge [1]
  double strain_lateral = 0;   ///< mean slope of u_x(x), u_y(y) in the middle third [1]
  double stress = 0;           ///< mean of the grip forces / area [Pa]
  double stress_interior = 0;  ///< Love-Weber nominal stress of the interior volume [Pa]
  double stress_top = 0;       ///< force on the top grip / area [Pa]
  double stress_bottom = 0;    ///< force on the bottom grip / area [Pa]
  std::int64_t broken = 0;     ///< beams broken so far
  /// kinetic energy of the free particles relative to the imposed affine axial velocity
  /// field v_z = strain rate x (z - z_mid) (translation + rotation) [J]
  double kinetic = 0;
  double elastic = 0;  ///< beam + contact elastic energy [J]
};

/// What the test measured, with its uncertainty and cost.
struct CalibrationResult {
  LoadingMode mode = LoadingMode::tension;
  double youngs_modulus = 0;     ///< E from interior stress vs local strain: the bulk value [Pa]
  double youngs_modulus_se = 0;  ///< standard error of that slope [Pa]
  /// E from grip stress (bounding-box area) vs local strain [Pa]
  double youngs_modulus_boundary = 0;
  double youngs_modulus_boundary_se = 0;  ///< its standard error [Pa]
  double youngs_modulus_grip = 0;         ///< E from grip stress vs grip strain [Pa]
  double youngs_modulus_grip_se = 0;      ///< its standard error [Pa]
  double poisson_ratio = 0;               ///< nu = -d eps_lat / d eps_local [1]
  double poisson_ratio_se = 0;            ///< its standard error [1]
  double strength = 0;  ///< peak |grip stress| (bounding-box area), checked every step [Pa]
  double strength_interior = 0;  ///< peak |interior stress| over the records [Pa]
  double strain_at_peak = 0;     ///< grip strain at the peak (signed) [1]
  bool failed = false;           ///< the stress fell below failure_drop x peak after the peak
  int fit_points = 0;            ///< records used for E and nu (after the ramp)
  double fit_max_strain = 0;     ///< |grip strain| up to which E and nu were fitted [1]
  /// kinetic / elastic energy at the peak (quasi-static check) [1]
  double kinetic_ratio_at_peak = 0;
  double kinetic_ratio_max = 0;       ///< its maximum over the fit range after the ramp [1]
  double grip_imbalance_at_peak = 0;  ///< |stress_top - stress_bottom| / |stress| at the peak [1]
  double strain_rate = 0;             ///< strain rate used [1/s]
  double time_step = 0;               ///< dt [s]
  double ramp_time = 0;               ///< duration of the grip velocity ramp [s]
  double beam_modulus = 0;            ///< the scene's E_b [Pa] (E / E_b is the calibration factor)
  double wave_speed = 0;              ///< c = sqrt(E_b / density) used for the automatic rate [m/s]
  double area = 0;                    ///< cross-section [m^2]
  double gauge_length = 0;            ///< initial distance of the innermost grip centres [m]
  double height = 0;                  ///< block height, far side to far side [m]
  double mean_diameter = 0;           ///< mean particle diameter [m]
  double solid_fraction = 0;          ///< sphere volume / block bounding box [1]
  std::size_t particles = 0;          ///< particles in the block
  std::size_t grip_particles = 0;     ///< particles in the two grips
  std::size_t beams = 0;              ///< beams at the start
  std::int64_t steps = 0;             ///< time steps run
  double wall_seconds = 0;            ///< wall time of the loading [s]
  double build_seconds = 0;           ///< wall time of packing and bonding the block [s]
  std::vector<CalibrationPoint> curve;  ///< the stress-strain curve
};

/// A block of the scene's packing kind (same size spread, seed and bonding rule:
/// sample.size_spread, sample.seed, sample.bond_length_factor): width x width x
/// aspect_ratio*width mean diameters carved from a periodic packing (pack_periodic_box,
/// stacked along z when the block is taller than the box), bonded along Delaunay edges of
/// the whole stack, scaled to mean particle diameter `mean_diameter` [m], centred on the z
/// axis with its bottom face one block height above z = 0. Throws fragkit::Error
/// (parameter) for a scene with sample.packing_file (the block needs fragkit's packer).
Packing calibration_block(const Scene& scene, const CalibrationParams& params,
                          double mean_diameter);

/// Mean particle diameter of the scene's sample [m] (packs it, using sample.cache_dir).
double scene_mean_diameter(const Scene& scene);

/// Runs the test on a given bonded sample (loaded along z; grips are the particles within
/// grip_diameters mean diameters of the bottom and top faces). Uses velocity Verlet
/// whatever the scene's integrator (the grips' prescribed motion needs it). Throws
/// fragkit::Error (parameter) for bad params, (data) for a sample without free particles
/// between the grips or too few records to fit.
CalibrationResult calibrate_sample(const Scene& scene, const Packing& sample,
                                   const CalibrationParams& params);

/// calibration_block + calibrate_sample for the scene.
CalibrationResult calibrate(const Scene& scene, const CalibrationParams& params);

/// A summary a person reads (Markdown): E, nu, strength, strain at peak with errors, the
/// quasi-static checks, sample and cost.
std::string calibration_report(const CalibrationResult& r, const std::string& scene_name);

/// Writes the curve as CSV (header: strain, stress_Pa, strain_lateral, broken_beams,
/// strain_local, stress_interior_Pa, stress_top_Pa, stress_bottom_Pa, time_s, kinetic_J,
/// elastic_J) through
/// AtomicOutput. Throws fragkit::Error (output) naming the path.
void write_calibration_csv(const CalibrationResult& r, const std::string& path);

}  // namespace fragkit::sim
