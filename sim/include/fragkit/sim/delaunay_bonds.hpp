// Beams along the Delaunay edges of particle centres (docs/model.md §2), via CGAL.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"

namespace fragkit::sim {

/// All finite edges (i < j, sorted) of the 3D Delaunay triangulation of `centre` (CGAL
/// Delaunay_triangulation_3, exact predicates). Duplicate points are merged by CGAL: only
/// the first of a set of coincident centres gets edges. Fewer than 2 points give none.
std::vector<BondPair> delaunay_edges(std::span<const Vec3> centre);

/// Which Delaunay edges become beams (scene keys sample.bonding, sample.bond_length_factor,
/// sample.touching_gap). Each rule reads only its own parameter.
struct BondCriterion {
  BondingRule rule = BondingRule::delaunay;
  double bond_length_factor = 1.5;  ///< delaunay: bond when l0 <= factor x (r_i + r_j) [1]
  double touching_gap = 0.005;      ///< touching: bond when l0 / (r_i + r_j) - 1 < gap [1]

  /// True when an edge of length l0 [m] between particles with r_i + r_j = touch [m] is a beam.
  bool bonds(double l0, double touch) const {
    if (rule == BondingRule::touching) return l0 / touch - 1 < touching_gap;
    return !(l0 > bond_length_factor * touch);
  }
  /// Throws fragkit::Error (parameter) naming the key of the rule's parameter when it is not
  /// finite and > 0.
  void check() const;
  /// "delaunay, l0 <= 1.5 (r_i + r_j)" or "touching, gap < 0.005".
  std::string describe() const;
};

/// The criterion of a scene's sample.
BondCriterion bond_criterion(const SampleParams& sample);

/// Bonds of a sample: Delaunay edges of all `centre`s with length <= bond_length_factor x
/// (r_i + r_j), kept only where both ends survive (keep_index[i] >= 0 is the particle's new
/// index, -1 = dropped; empty span = keep all, indices unchanged). Triangulating a larger
/// body than the one kept avoids long hull edges at the sample's surface. Result i < j,
/// sorted. Throws fragkit::Error (parameter) for bond_length_factor <= 0 and (data) for
/// mismatched sizes.
std::vector<BondPair> delaunay_bonds(std::span<const Vec3> centre, std::span<const double> radius,
                                     double bond_length_factor,
                                     std::span<const std::int32_t> keep_index = {});

/// The same with any criterion: the Delaunay edges for which criterion.bonds(l0, r_i + r_j).
/// `unbonded_edges`, if given, receives the number of Delaunay edges between kept particles
/// that the criterion left out. Throws what BondCriterion::check throws, and (data) for
/// mismatched sizes.
std::vector<BondPair> delaunay_bonds(std::span<const Vec3> centre, std::span<const double> radius,
                                     const BondCriterion& criterion,
                                     std::span<const std::int32_t> keep_index = {},
                                     std::int64_t* unbonded_edges = nullptr);

}  // namespace fragkit::sim
