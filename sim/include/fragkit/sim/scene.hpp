// A scene: everything one impact simulation needs, in SI units. Filled from a TOML file
// (sections mirror the sub-structs: [sample], [beam], [breaking], [healing], [contact],
// [wall], [impact], [integration], [output]) or from the embedded default, then validated.
// What a scene does not name is not built: no healing bookkeeping without healing_time,
// no tangential contact history without friction, no snapshot buffers without snapshots.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace fragkit::sim {

/// What sample.density means: the particles' material (particle) or the sphere as a whole (bulk).
enum class DensityKind { particle, bulk };

/// Which Delaunay edges become beams: all up to a length (delaunay) or only near-contacts
/// (touching).
enum class BondingRule { delaunay, touching };

/// How the sample is made.
struct SampleParams {
  double sphere_diameter = 4e-3;  ///< diameter D of the sphere [m]
  /// particle count N carved into the sphere. The default (2000) keeps a default impact to
  /// about a minute on 2 cores; the letter used N = 24 000 (data-samples/scenes/*.toml).
  std::int64_t target_particles = 2000;
  double size_spread = 0.05;  ///< radii uniform in r_mean*(1 +- size_spread) [1]
  double density = 900.0;  ///< density [kg/m^3], of the particles or of the sphere (density_kind)
  /// particle: density is the particles' material density; bulk: the sphere's, so that its mass
  /// is density pi D^3 / 6 (the particles get density / solid fraction; sample_density.hpp)
  DensityKind density_kind = DensityKind::particle;
  std::uint64_t seed = 1;    ///< packing seed (positions, radii)
  std::string packing_file;  ///< if set: read positions/radii (+bonds) from here
  /// metres per length unit of a text packing_file (1e-3: mm) [m]
  double packing_length_unit = 1.0;
  std::string bond_file;  ///< if set: bond list 'i j [tag]' for packing_file (ids as in it)
  std::string cache_dir;  ///< if set: cache packings here, keyed by parameters
  /// delaunay: every Delaunay edge with l0 <= bond_length_factor (r_i + r_j) is a beam;
  /// touching: only edges whose gap l0 / (r_i + r_j) - 1 < touching_gap (the letter's
  /// "neighboring elements in contact"). Each rule reads only its own key.
  BondingRule bonding = BondingRule::delaunay;
  /// bonding = delaunay: drop Delaunay edges longer than this x touching distance [1]
  double bond_length_factor = 1.5;
  /// bonding = touching: bond a Delaunay edge when l0 / (r_i + r_j) - 1 < touching_gap [1]
  double touching_gap = 0.005;
  /// solid fraction of the random gas the packer quenches [1]: 0.625 gives a bulk packing of
  /// 0.621 with 6.1 contacts per particle, 0.635 (near jamming) 0.631 with 6.3 at about 8 x
  /// the packing time; a gas that does not relax is retried 0.0025 lower (packer.hpp)
  double packer_start_fraction = 0.625;
};

/// Elastic beams along Delaunay edges (docs/model.md §2).
struct BeamParams {
  double youngs_modulus = 1.3e9;  ///< beam Young's modulus E_b [Pa]
  double shear_modulus = 0.5e9;   ///< beam shear modulus G_b [Pa]
  double diameter_ratio = 1.0;    ///< beam diameter / mean diameter of its two particles [1]
  /// "euler_bernoulli" (shear-rigid, the default) or "timoshenko" (shear-flexible:
  /// Phi = 12 EI/(kappa G_b A l0^2) with G_b = shear_modulus, kappa = shear_coefficient)
  std::string law = "euler_bernoulli";
  /// Timoshenko shear coefficient kappa [1] (circular section: about 0.9)
  double shear_coefficient = 0.9;
};

/// Breaking rule, paper Eq. (1), with optional Weibull disorder of the thresholds.
struct BreakingParams {
  double threshold_strain = 0.02;      ///< eps_th [1]
  double threshold_bending_deg = 1.0;  ///< Theta_th [degrees] (scene files use degrees)
  double weibull_shape = 0.0;          ///< Weibull shape k of the thresholds; 0 = no disorder
  std::uint64_t disorder_seed = 1;     ///< seed of the threshold disorder
};

/// Healing of broken contacts under compression (plasticity).
struct HealingParams {
  std::optional<double> healing_time;  ///< t_h [s]; absent = brittle (no healing at all)
  bool any_touching_pair = false;      ///< false: only pairs whose beam broke may heal
  /// What "pressed" means: false = the particles overlap (docs/model.md §5); true = closer than the
  /// rest length l0 of the pair's last beam (pairs that never had one: closer than r_i + r_j),
  /// so a broken Delaunay beam across a gap heals once compressed.
  bool pressed_below_rest_length = false;
};

/// Hertz contacts between overlapping particles (bonded or not) and with the wall.
struct ContactParams {
  double youngs_modulus = 1.3e9;  ///< particle Young's modulus for Hertz [Pa]
  double poisson_ratio = 0.35;    ///< particle Poisson ratio [1]
  double normal_damping = 0.0;    ///< normal damping rate gamma_n [1/s] (F = -gamma_n m_eff v_n)
  double friction_coefficient = 0.0;  ///< Coulomb mu; 0 = no friction, no tangential history
  /// gamma_t [1/s]: F_t = -min(mu F_n, gamma_t m_eff |v_t|) v_t^ (only with mu > 0)
  double tangential_damping = 1e6;
};

/// The rigid, fixed, frictionless wall (plane z = 0, normal +z).
struct WallParams {
  double youngs_modulus = 70e9;  ///< wall Young's modulus [Pa]
  double poisson_ratio = 0.22;   ///< wall Poisson ratio [1]
};

/// Loading: the sphere starts just above the wall moving towards it.
struct ImpactParams {
  double velocity = 75.0;  ///< impact speed v0 [m/s] along -z
};

enum class Integrator { velocity_verlet, gear5 };

/// Which events restart the stop rule's quiet window (docs/model.md §6).
enum class QuietCounts {
  openings,          ///< breaks whose beam is not healed again within t_h + 2 steps
  breaks,            ///< every break
  breaks_and_heals,  ///< every break and every heal
  fragments          ///< changes of the fragments: splits that last split_time, joins
};

/// Time stepping and stopping.
struct IntegrationParams {
  Integrator integrator = Integrator::velocity_verlet;
  /// dt [s]; absent = automatic; above the stable bound = refused
  std::optional<double> time_step;
  /// automatic dt = safety x stable bound [1] (Gear's bound is half Verlet's)
  double safety = 0.2;
  double max_time = 2e-4;  ///< stop at this simulated time [s]
  /// The stop rule's window: stop after this many counted steps without an event (quiet_counts),
  /// counted while no particle of the largest fragment touches the wall, after first contact
  std::int64_t quiet_steps = 1000;
  double quiet_time = 10e-6;  ///< ... and at least this much simulated time [s]
  QuietCounts quiet_counts = QuietCounts::fragments;  ///< the events that restart the window
  /// quiet_counts = fragments with healing: a fragment counts as split once the beams that held
  /// it stayed broken this long [s] (and at least t_h + 2 steps); shorter is flicker
  double split_time = 1e-6;
  std::int32_t threads = 0;  ///< OpenMP threads; 0 = all cores
  /// Verlet-list skin as a fraction of the mean particle radius [1]: pairs closer than
  /// r_i + r_j + skin are listed, and the list is rebuilt once a particle moved its margin
  /// (at least skin/2; NeighbourList in contact.hpp)
  double neighbour_skin = 0.4;
};

/// What the run writes. Nothing else is computed for output.
struct OutputParams {
  bool time_series = true;             ///< energies, broken/healed counts, wall force vs time
  double time_series_interval = 1e-7;  ///< sampling interval of the time series [s]
  bool bond_log = true;                ///< every break and heal (time, position, mode)
  bool final_state = true;             ///< final particle and beam states
  bool snapshots = false;              ///< snapshots + XDMF for ParaView
  double snapshot_interval = 1e-6;     ///< [s]
  bool progress = true;                ///< status line on stderr
};

/// The whole scene.
struct Scene {
  std::string name = "default";
  SampleParams sample;
  BeamParams beam;
  BreakingParams breaking;
  HealingParams healing;
  ContactParams contact;
  WallParams wall;
  ImpactParams impact;
  IntegrationParams integration;
  OutputParams output;

  /// Throws fragkit::Error (parameter) naming the key (e.g. "breaking.threshold_bending_deg"),
  /// its value and the allowed range.
  void validate() const;
};

}  // namespace fragkit::sim
