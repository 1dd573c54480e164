// Generator of scan-like images with exact ground truth: fragments of known pixel
// area and moments, then blur, noise, a background gradient and dust. Used by the
// tests, the benchmarks and to make data-samples/scans.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "fragkit/imaging/grey_image.hpp"

namespace fragkit::imaging {

/// What to draw. Levels are fractions of full scale (255 or 65535).
struct SyntheticScanParams {
  int width_px = 640, height_px = 480;
  int bit_depth = 8;  ///< 8 or 16
  std::uint64_t seed = 1;
  int n_fragments = 40;  ///< isolated fragments (placed apart, >= gap_px)
  /// equivalent radius range, log-uniform [px] (2..60 spans ~3 decades in area)
  double min_radius_px = 2.0;
  double max_radius_px = 60.0;
  double elongated_fraction = 0.3;  ///< fraction with aspect ratio 2..4
  int n_touching_pairs = 2;         ///< pairs drawn overlapping (one component each)
  int n_border = 3;                 ///< fragments cut by the image edge
  int n_dust = 40;                  ///< dust specks of 1-3 px (below the detection limit)
  double gap_px = 5.0;              ///< minimum gap between separate fragments [px]
  double blur_sigma_px = 1.0;       ///< Gaussian blur of the optics [px]
  double noise_sigma = 0.01;        ///< Gaussian pixel noise [fraction of full scale]
  double background = 0.08;         ///< background level at the centre [fraction]
  double gradient = 0.10;           ///< background change across the image diagonal [fraction]
  double fragment = 0.80;           ///< fragment level above background [fraction]
  /// >= 0: each fragment gets its own level, uniform in [fragment_min, fragment] (drawn from
  /// a stream of its own, so the shapes do not change); < 0: all at `fragment`.
  double fragment_min = -1;
};

/// One true component (fragments drawn overlapping form one), exact on the crisp image.
struct TruthComponent {
  std::int64_t id = 0;          ///< 1..n
  std::int64_t area_px = 0;     ///< pixel count [px]
  double cx_px = 0, cy_px = 0;  ///< centroid [px]
  double sqrt_I1_I2 = 1;        ///< with the unit-square convention of Shape
  bool touches_border = false;
  int n_parts = 1;  ///< fragments drawn into this component
};

struct SyntheticScan {
  GreyImage image;                    ///< the rendered scan
  GreyImage truth_mask;               ///< crisp fragment mask (8-bit, 255 = fragment), before blur
  std::vector<TruthComponent> truth;  ///< components of truth_mask (8-connected), raster order
};

/// Draws a scan (irregular polygons, harmonic blobs and ellipses, some elongated, some
/// touching, some at the border), reproducible from params.seed.
SyntheticScan generate_scan(const SyntheticScanParams& params);

/// Ground truth of a binary mask (> 0 = fragment), 8-connected, computed by direct
/// summation over pixels (independent of the analysis code path).
std::vector<TruthComponent> truth_components(const GreyImage& mask);

/// Writes the ground truth as CSV: id,area_px,cx,cy,sqrt_I1_I2,touches_border,n_parts.
void write_truth_csv(const std::vector<TruthComponent>& truth, const std::filesystem::path& path);

}  // namespace fragkit::imaging
