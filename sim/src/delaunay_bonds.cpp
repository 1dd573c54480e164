#include "fragkit/sim/delaunay_bonds.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fragkit/error.hpp"

namespace fragkit::sim {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::int32_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
}  // namespace

std::vector<BondPair> delaunay_edges(std::span<const Vec3> centre) {
  std::vector<BondPair> edges;
  if (centre.size() < 2) return edges;
  std::vector<std::pair<Kernel::Point_3, std::int32_t>> pts;
  pts.reserve(centre.size());
  for (std::size_t i = 0; i < centre.size(); ++i)
    pts.emplace_back(Kernel::Point_3(centre[i][0], centre[i][1], centre[i][2]),
                     static_cast<std::int32_t>(i));
  const Delaunay dt(pts.begin(), pts.end());  // spatially sorted insertion inside CGAL
  edges.reserve(dt.number_of_finite_edges());
  for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
    std::int32_t a = e->first->vertex(e->second)->info();
    std::int32_t b = e->first->vertex(e->third)->info();
    if (a > b) std::swap(a, b);
    edges.push_back({a, b});
  }
  std::sort(edges.begin(), edges.end(), [](const BondPair& x, const BondPair& y) {
    return x.i != y.i ? x.i < y.i : x.j < y.j;
  });
  return edges;
}

void BondCriterion::check() const {
  if (rule == BondingRule::touching) {
    if (!(touching_gap > 0 && std::isfinite(touching_gap)))
      throw Error::parameter("Scene", "sample.touching_gap", fmt::format("{}", touching_gap),
                             "touching_gap > 0 (with sample.bonding = touching)");
  } else if (!(bond_length_factor > 0)) {
    throw Error::parameter("Scene", "sample.bond_length_factor",
                           fmt::format("{}", bond_length_factor), "bond_length_factor > 0");
  }
}

std::string BondCriterion::describe() const {
  return rule == BondingRule::touching
             ? fmt::format("touching, gap l0/(r_i + r_j) - 1 < {}", touching_gap)
             : fmt::format("delaunay, l0 <= {} (r_i + r_j)", bond_length_factor);
}

BondCriterion bond_criterion(const SampleParams& s) {
  BondCriterion c;
  c.rule = s.bonding;
  c.bond_length_factor = s.bond_length_factor;
  c.touching_gap = s.touching_gap;
  return c;
}

std::vector<BondPair> delaunay_bonds(std::span<const Vec3> centre, std::span<const double> radius,
                                     double bond_length_factor,
                                     std::span<const std::int32_t> keep_index) {
  BondCriterion c;
  c.bond_length_factor = bond_length_factor;
  return delaunay_bonds(centre, radius, c, keep_index);
}

std::vector<BondPair> delaunay_bonds(std::span<const Vec3> centre, std::span<const double> radius,
                                     const BondCriterion& criterion,
                                     std::span<const std::int32_t> keep_index,
                                     std::int64_t* unbonded_edges) {
  criterion.check();
  if (radius.size() != centre.size() || (!keep_index.empty() && keep_index.size() != centre.size()))
    throw Error::data("delaunay_bonds",
                      fmt::format("{} centres, {} radii, {} keep indices", centre.size(),
                                  radius.size(), keep_index.size()));
  std::vector<BondPair> bonds;
  std::int64_t left_out = 0;
  for (const BondPair& e : delaunay_edges(centre)) {
    std::int32_t a = e.i, b = e.j;
    if (!keep_index.empty()) {
      a = keep_index[e.i];
      b = keep_index[e.j];
      if (a < 0 || b < 0) continue;
      if (a > b) std::swap(a, b);
    }
    double d2 = 0;
    for (int k = 0; k < 3; ++k)
      d2 += (centre[e.j][k] - centre[e.i][k]) * (centre[e.j][k] - centre[e.i][k]);
    if (criterion.bonds(std::sqrt(d2), radius[e.i] + radius[e.j]))
      bonds.push_back({a, b});
    else
      ++left_out;
  }
  if (unbonded_edges) *unbonded_edges = left_out;
  std::sort(bonds.begin(), bonds.end(), [](const BondPair& x, const BondPair& y) {
    return x.i != y.i ? x.i < y.i : x.j < y.j;
  });
  return bonds;
}

}  // namespace fragkit::sim
