// The union of discs in the plane: its exact area and second moments (Green's theorem over
// the uncovered boundary arcs), and its exact coverage of every pixel of a grid. This is what
// a flatbed scanner sees of a fragment made of spherical particles lying on the glass: the
// orthographic projection of each sphere is a disc, the fragment's shadow their union.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace fragkit::studies {

/// A disc: centre (x, y) and radius r, any length unit (pixels for the rasterizer).
struct Disc {
  double x = 0, y = 0, r = 0;
};

/// Area and central second moments of a union of discs (same unit as the discs).
struct DiscUnionMoments {
  double area = 0;        ///< [unit^2]
  double cx = 0, cy = 0;  ///< centroid [unit]
  double ixx = 0, iyy = 0,
         ixy = 0;  ///< central second moments per unit area, e.g. ixx = <(x - cx)^2> [unit^2]
  double i1 = 0, i2 = 0;  ///< eigenvalues of [[ixx, ixy], [ixy, iyy]], i1 >= i2 [unit^2]
  double sqrt_i1_i2 = 1;  ///< sqrt(i1 / i2) >= 1 [1] (the letter's shape check)
};

/// A piece of the union's boundary: the arc of disc `disc` from angle t0 to t1 > t0 [rad]
/// (counter-clockwise about the disc's centre, so the union lies to its left; holes come out
/// clockwise about themselves automatically).
struct BoundaryArc {
  std::size_t disc = 0;
  double t0 = 0, t1 = 0;
};

/// The boundary arcs of the union. A disc lying inside another contributes none (of two
/// identical discs the one with the lower index is kept). Neighbours are found on a grid of
/// cells of the largest diameter, so the cost is ~ n k log k for n discs with k neighbours.
/// Discs with r <= 0 are ignored.
std::vector<BoundaryArc> union_boundary(std::span<const Disc> discs);

/// Exact area and moments (to rounding) by Green's theorem over union_boundary: area =
/// 1/2 oint (x dy - y dx), int x^2 dA = oint x^3/3 dy, and so on, each arc integrated in
/// closed form. Throws fragkit::Error (data) for an empty union.
DiscUnionMoments union_moments(std::span<const Disc> discs);
/// The same from boundary arcs already computed (union_boundary of these discs, or of the
/// same discs moved: arcs do not change under translation).
DiscUnionMoments union_moments(std::span<const Disc> discs, std::span<const BoundaryArc> arcs);

/// Exact coverage of pixels by the union: pixel (i, j) is the unit square [x0 + i, x0 + i + 1]
/// x [y0 + j, y0 + j + 1]; the result (row-major, width x height) holds the area of the union
/// inside each pixel [px^2, in 0..1]. Green's theorem on (union ∩ pixel) with the form
/// (x - left edge) dy: the left, top and bottom edges contribute nothing, the right edge the
/// length of its part inside the union (intervals of the discs on that grid line), and the
/// boundary arcs, cut at every grid line, their integral in closed form. The only error is
/// rounding (sum over the pixels equals union_moments().area to ~1e-12 relative, tested).
/// Discs must lie inside the window (fragkit::Error (data) otherwise).
std::vector<double> union_coverage(std::span<const Disc> discs, std::int64_t x0, std::int64_t y0,
                                   int width, int height);
/// The same from boundary arcs already computed (see union_moments).
std::vector<double> union_coverage(std::span<const Disc> discs, std::span<const BoundaryArc> arcs,
                                   std::int64_t x0, std::int64_t y0, int width, int height);

}  // namespace fragkit::studies
