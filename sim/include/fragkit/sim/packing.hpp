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

/// Particle centres [m], radii [m] and bonds of a sample. Units are SI.
struct Packing {
  std::vector<Vec3> position;     ///< particle centres [m]
  std::vector<double> radius;     ///< particle radii [m]
  std::vector<BondPair> bonds;    ///< beams (i < j), empty until bonded
  std::uint64_t seed = 0;         ///< seed it was made from (0 when read from a file)
  std::string origin;             ///< how it was made (packer parameters or file name)

  std::size_t size() const { return position.size(); }
  /// Solid fraction of the spheres inside the bounding sphere of the sample [1].
  double solid_fraction() const;
  /// Mean number of bonds per particle, 2 * bonds / particles [1].
  double coordination_number() const;
};

}  // namespace fragkit::sim
