// A bonded-particle sample: sphere centres, radii and the bond (beam) list, before any
// dynamics. Made by the packer (pack_sphere), read from a file, or cached.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fragkit::sim {

using Vec3 = std::array<double, 3>;

/// A bond between particles i < j (indices into Packing::position).
struct BondPair {
  std::int32_t i = 0;
  std::int32_t j = 0;
};

/// Particle centres [m], radii [m] and bonds of a sample. Units are SI. Packings made by
/// the packer are centred on the origin.
struct Packing {
  std::vector<Vec3> position;   ///< particle centres [m]
  std::vector<double> radius;   ///< particle radii [m]
  std::vector<BondPair> bonds;  ///< beams (i < j), empty until bonded
  std::uint64_t seed = 0;       ///< seed it was made from (0 when read from a file)
  std::string origin;           ///< how it was made (packer parameters or file name)
  /// Delaunay edges between the sample's particles that the bonding rule left unbonded;
  /// -1 when unknown (bonds from a file, or a file written before this was recorded)
  std::int64_t unbonded_edges = -1;

  std::size_t size() const { return position.size(); }
  /// Solid fraction of the spheres inside the bounding sphere of the sample [1]: total
  /// sphere volume / (4/3 pi R^3), R = max |x_i - c| + r_i about the centroid c. The
  /// surface layer makes this a few per cent lower than the bulk value of the packer.
  double solid_fraction() const;
  /// Solid fraction inside the ball of `radius` [m] about the centroid [1]: the exact volume
  /// of the spheres inside the ball (sphere-sphere lens volumes) / the ball's volume. With a
  /// radius two mean diameters below bounding_radius() this is the bulk value, free of
  /// the surface layer.
  double solid_fraction_within(double radius) const;
  /// solid_fraction_within(bounding_radius() - 4 x mean radius), or solid_fraction() when the
  /// sample is too small for that core [1].
  double core_solid_fraction() const;
  /// Mean number of bonds per particle, 2 * bonds / particles [1].
  double coordination_number() const;
  /// Centroid of the particle centres (unweighted) [m].
  Vec3 centroid() const;
  /// Radius of the bounding sphere about the centroid, max |x_i - c| + r_i [m].
  double bounding_radius() const;
  /// Total mass for a material density [kg/m^3] -> [kg].
  double mass(double density) const;
  /// Throws fragkit::Error (data) naming `where` if sizes differ, a radius is not finite
  /// and > 0, a coordinate is not finite, or a bond index is out of range or has i >= j.
  void check(const std::string& where) const;
};

}  // namespace fragkit::sim
