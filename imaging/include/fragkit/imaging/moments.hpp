// Area, centroid and second moments of a pixel set, from integer sums (exact).
#pragma once

#include <cstdint>

namespace fragkit::imaging {

/// Integer sums over the pixels of one component, coordinates relative to an origin
/// (x0, y0) (the component's bounding-box corner, so the sums stay small and exact).
struct MomentSums {
  std::int64_t n = 0;                      ///< pixel count
  std::int64_t sx = 0, sy = 0;             ///< sum of x, y [px]
  std::int64_t sxx = 0, syy = 0, sxy = 0;  ///< sum of x^2, y^2, x*y [px^2]

  /// Adds the pixels (x, y) for x in [x_begin, x_end) of one row (a run), relative coordinates.
  void add_run(std::int64_t y, std::int64_t x_begin, std::int64_t x_end);
  void add(const MomentSums& o);
};

/// Shape of a component. Convention: every pixel is a unit square centred on its
/// integer coordinates, so the second moments are those over pixel centres plus 1/12
/// on each axis (the exact moments of the union of squares). A 2 x 5 rectangle gives
/// sqrt(I1/I2) = 2.5 and one pixel gives 1 (scikit-image's inertia_tensor, over pixel
/// centres only, gives 2.83 and 0/0).
struct Shape {
  double area_px = 0;           ///< pixel count w [px]
  double cx_px = 0, cy_px = 0;  ///< centroid [px] (pixel centres at integer coordinates)
  double mu20_px2 = 0;          ///< variance in x incl. 1/12 [px^2]
  double mu02_px2 = 0;          ///< variance in y incl. 1/12 [px^2]
  double mu11_px2 = 0;          ///< covariance xy [px^2]
  double I1_px2 = 0,
         I2_px2 = 0;      ///< eigenvalues I1 >= I2 of the 2D inertia tensor per unit area [px^2]
  double sqrt_I1_I2 = 1;  ///< shape isotropy sqrt(I1/I2) >= 1 (paper, Fig. 1 inset)
};

/// Shape from sums taken relative to (x0, y0) [px].
Shape shape_from_sums(const MomentSums& s, double x0, double y0);

}  // namespace fragkit::imaging
