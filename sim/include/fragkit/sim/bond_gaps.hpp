// The gaps of a sample's bonds, g = l0 / (r_i + r_j) - 1 (0: touching, < 0: overlapping), and
// the beams per particle: what `fragsim pack` and `fragsim info` report about a bonding rule.
#pragma once

#include <cstdint>
#include <string>

#include "fragkit/sim/packing.hpp"

namespace fragkit::sim {

/// Distribution of the bond gaps and the beam count per particle of a packing.
struct BondGapStats {
  std::size_t bonds = 0;      ///< bonds counted
  std::size_t particles = 0;  ///< particles of the packing
  /// gap quantiles [1]: min, 5 %, 25 %, 50 %, 75 %, 95 %, max, linear interpolation between
  /// order statistics (Hyndman and Fan's type 7, R's default): q(p) = g_(h) + (h - floor h)
  /// (g_(h+1) - g_(h)), h = (bonds - 1) p, sorted gaps g_(0..bonds-1). All 0 without bonds.
  double min = 0, q05 = 0, q25 = 0, median = 0, q75 = 0, q95 = 0, max = 0;
  double beams_per_particle = 0;            ///< mean, 2 bonds / particles [1]
  std::int64_t beams_per_particle_min = 0;  ///< fewest beams of a particle
  std::int64_t beams_per_particle_max = 0;  ///< most beams of a particle
  std::size_t particles_without_beam = 0;   ///< particles with no beam at all
  /// Delaunay edges between the sample's particles that the bonding rule left out
  /// (Packing::unbonded_edges; -1: unknown, e.g. bonds read from a file)
  std::int64_t unbonded_edges = -1;
};

/// The statistics of `packing` (its positions, radii and bonds). Throws fragkit::Error (data)
/// for a bond index out of range.
BondGapStats bond_gap_stats(const Packing& packing);

/// Three lines for reports ("bond gaps", "beam count", "unbonded"), labels padded to
/// `label_width` characters (fragsim pack: 15, fragsim info of a run file: 14).
std::string bond_gap_report(const BondGapStats& stats, std::size_t label_width = 15);

}  // namespace fragkit::sim
