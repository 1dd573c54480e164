// Morphology of a run's final state (paper Fig. 1): how far the largest fragment is
// permanently flattened at the wall contact, how wide its flat contact zone is, and whether
// the cracks above it are meridional (vertical planes through the impact axis, opened by hoop
// tension) rather than isotropic. The impact axis is z (the wall is the plane z = 0, the
// sphere moves along -z); lengths in metres, angles in degrees where a name says `_deg`.
//
// Definitions (all measured on the final state, i.e. after the rebound when the run stopped
// quietly, in the body frame of the largest fragment: its final positions rotated back by the
// rigid rotation R that best maps its initial onto its final positions (Kabsch), so a fragment
// that tumbles after the rebound is measured along its own impact axis R e_z):
//   D             initial diameter: extent of the initial sample along z, max(z + r) - min(z - r)
//   h             height of the largest fragment along z, max(z + r) - min(z - r) over its
//   particles flattening    1 - h / D (0 for an undeformed sphere, > 0 when squashed) lateral
//   largest width of the largest fragment across z: max over directions u in the
//                 xy plane of max(p.u + r) - min(p.u - r) (180 directions, 1 degree apart)
//   contact zone  the particles of the largest fragment whose lowest point z - r lies within one
//                 mean particle diameter d of the fragment's lowest point z_low
//   a             contact-zone radius: largest lateral distance of a contact-zone particle's
//                 surface (rho_i + r_i) from the zone's centroid axis (mass-weighted)
//   a_initial     the same on the same particles in the initial configuration: an undeformed
//                 sphere already has a cap of radius ~ sqrt(D d) within d of its lowest point
//   cracks        beams broken at the end (not re-healed; candidates of healing.any_touching_pair
//                 that never carried load are not beams) whose two particles both lie above the
//                 contact zone (z - r >= z_low + d in the final state); this holds every such
//                 beam inside the largest fragment and those between pieces thrown above it
//   n, e_phi      bond direction of a crack and the azimuthal unit vector at its midpoint about
//                 the vertical axis through the centre of mass, both in the initial
//                 configuration (the direction the bond had when the load broke it is not kept;
//                 the initial one is defined even after the pieces flew apart)
//   meridional    |n . e_phi| > cos 30 deg: the bond is nearly hoop-directed, so the crack it
//                 opens is a meridional plane. For isotropic n the share is 1 - cos 30 deg = 0.134.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/simulation.hpp"

namespace fragkit::sim {

/// Share of isotropic bond directions with |n . e_phi| > cos 30 deg: 1 - cos 30 deg [1].
inline constexpr double kIsotropicMeridionalShare = 0.13397459621556135;

/// Parameters of the measure.
struct MorphologyParams {
  /// a crack is meridional when |n . e_phi| > cos(this) [deg], in (0, 90)
  double meridional_angle_deg = 30.0;
  /// directions in [0, 180) deg sampled for the lateral extent, >= 1
  int lateral_directions = 180;
  /// Throws fragkit::Error (parameter) naming the field, its value and the rule.
  void validate() const;
};

/// The morphology of one final state (definitions in the file comment). SI units.
struct Morphology {
  std::int64_t particles = 0;           ///< N
  double initial_diameter = 0.0;        ///< D [m]
  double mean_particle_diameter = 0.0;  ///< d, twice the mean radius [m]
  std::int64_t largest_particles = 0;   ///< particles in the largest fragment (id 0)
  double largest_mass_fraction = 0.0;   ///< M_max / M0 [1]
  double height = 0.0;                  ///< h [m]
  double flattening = 0.0;              ///< 1 - h / D [1]
  double lateral_extent = 0.0;          ///< [m]
  double lateral_ratio = 0.0;           ///< lateral_extent / D [1]
  std::int64_t contact_particles = 0;   ///< particles in the contact zone
  double contact_radius = 0.0;          ///< a [m]
  double contact_ratio = 0.0;           ///< a / (D / 2) [1]
  double contact_radius_initial = 0.0;  ///< a_initial [m]
  double contact_ratio_initial = 0.0;   ///< a_initial / (D / 2) [1]
  double lowest_point = 0.0;  ///< lowest point of the largest fragment in the world frame, min(z -
                              ///< r) [m] (> 0: off the wall)
  /// centre-of-mass velocity of the largest fragment along z [m/s] (> 0: rebounding)
  double velocity_z = 0.0;
  double tilt_deg = 0.0;  ///< angle between z and the largest fragment's impact axis R e_z (Kabsch
                          ///< rotation) [deg]
  std::int64_t cracks = 0;              ///< broken beams above the contact zone (see file comment)
  std::int64_t meridional = 0;          ///< of which |n . e_phi| > cos(meridional_angle_deg)
  double meridional_share = 0.0;        ///< meridional / cracks (0 without cracks) [1]
  double meridional_share_error = 0.0;  ///< binomial standard error sqrt(p (1 - p) / cracks) [1]
  /// initial beams (any state) with both particles above the contact zone
  std::int64_t region_beams = 0;
  double region_meridional_share = 0.0;  ///< their meridional share: the packing's own baseline [1]
  /// cracks whose last break was by the strain term (bond log)
  std::int64_t cracks_stretching = 0;
  std::int64_t cracks_bending = 0;  ///< cracks whose last break was by the bending/shear term
  /// cracks without a break in the bond log (no log written)
  std::int64_t cracks_mode_unknown = 0;
};

/// Measures the morphology of `final_state` against the `initial` sample (positions, radii and
/// bonds as in the run file's /packing; its bonds are the first beams of the final state).
/// `bond_log` (may be null) gives the break mode of each crack. Throws fragkit::Error (data)
/// naming the column when the final state and the sample disagree (particle count, beam pairs)
/// or a column has the wrong length, and (parameter) for bad params.
Morphology measure_morphology(const FinalState& final_state, const Packing& initial,
                              const BondLog* bond_log = nullptr,
                              const MorphologyParams& params = {});

/// One run file's morphology with what a table of runs needs beside it.
struct MorphologyRow {
  std::string run_file;          ///< path as given
  std::string scene;             ///< scene name
  double impact_velocity = 0.0;  ///< v0 [m/s]
  std::int64_t fragments = 0;    ///< fragments at the end
  double kinetic_kept = 0.0;  ///< final kinetic energy (translation + rotation) / input energy [1];
                              ///< NaN without a time series
  double simulated_time = 0.0;  ///< [s]
  std::string stop_reason;      ///< "quiet" or "max_time"
  Morphology morphology;
};

/// Reads /final, /packing, /bond_log (when present), /scene, /summary and /time_series of a
/// run file and measures it. Throws fragkit::Error: (missing_file) for a missing file,
/// (input_file) naming the file and dataset when it is not a run file or has no final state.
MorphologyRow read_morphology(const std::filesystem::path& run_file,
                              const MorphologyParams& params = {});

/// What `fragsim info` prints under the run summary: the lines "morphology ..." (flattening,
/// lateral extent, contact zone now and initially, tilt, rebound; flagged when the fragment
/// still overlaps the wall) and "cracks ..." (count,
/// meridional share with its error against 0.134 and the region's beams, modes).
std::string morphology_report(const Morphology& m);

/// Header line of the morphology CSV (column names with units), without newline.
std::string morphology_csv_header();
/// One CSV line (no newline) for `row`, columns as morphology_csv_header.
std::string morphology_csv_line(const MorphologyRow& row);
/// Writes header + one line per row to `path` atomically. Throws fragkit::Error (output).
void write_morphology_csv(const std::filesystem::path& path,
                          const std::vector<MorphologyRow>& rows);

}  // namespace fragkit::sim
