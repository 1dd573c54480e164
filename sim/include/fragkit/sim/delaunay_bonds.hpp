// Beams along the Delaunay edges of particle centres (docs/model.md §2), via CGAL.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fragkit/sim/packing.hpp"

namespace fragkit::sim {

/// All finite edges (i < j, sorted) of the 3D Delaunay triangulation of `centre` (CGAL
/// Delaunay_triangulation_3, exact predicates). Duplicate points are merged by CGAL: only
/// the first of a set of coincident centres gets edges. Fewer than 2 points give none.
std::vector<BondPair> delaunay_edges(std::span<const Vec3> centre);

/// Bonds of a sample: Delaunay edges of all `centre`s with length <= bond_length_factor x
/// (r_i + r_j), kept only where both ends survive (keep_index[i] >= 0 is the particle's new
/// index, -1 = dropped; empty span = keep all, indices unchanged). Triangulating a larger
/// body than the one kept avoids long hull edges at the sample's surface. Result i < j,
/// sorted. Throws fragkit::Error (parameter) for bond_length_factor <= 0 and (data) for
/// mismatched sizes.
std::vector<BondPair> delaunay_bonds(std::span<const Vec3> centre, std::span<const double> radius,
                                     double bond_length_factor,
                                     std::span<const std::int32_t> keep_index = {});

}  // namespace fragkit::sim
