// Private: background model and foreground mask (automatic or fixed threshold).
#pragma once

#include <opencv2/core.hpp>

#include "fragkit/imaging/scan_analysis.hpp"

namespace fragkit::imaging::detail {

/// What the thresholding found, for the ScanResult.
struct ThresholdInfo {
  double threshold_level = 0;
  double background_level = 0;
  double noise_sigma = 0;
  double fragment_contrast = 0;
};

/// Per-pixel threshold: a pixel of value v is a fragment pixel when v > level(x, y),
/// level = floor(background(x, y) + offset) (fixed mode: floor(fixed level)).
struct RowLevels {
  int width = 0, max_level = 255;
  int degree = -1;  ///< background polynomial degree; -1 = fixed level
  double c[6] = {0, 0, 0, 0, 0, 0};
  double x_mid = 0, y_mid = 0, x_scale = 1, y_scale = 1;
  double offset = 0;  ///< threshold above background (fixed: the level) [grey levels]
  /// Integer levels of row y (may be < 0 or > max_level).
  void fill_int(int y, int* level) const;
  /// Levels of row y clamped to [0, max_level]; scratch holds `width` ints.
  void fill(int y, std::uint16_t* level, int* scratch) const;
};

/// Fits the background and places the threshold (automatic) or takes the fixed level.
/// grey: CV_8UC1 or CV_16UC1 with levels up to max_level.
RowLevels foreground_levels(const cv::Mat& grey, int max_level, const ScanParams& p,
                            ThresholdInfo& info);

/// CV_8UC1 mask (255 = fragment) from the levels.
cv::Mat foreground_mask(const cv::Mat& grey, const RowLevels& levels);

/// Fills background regions not connected to the image border (holes in fragments).
void fill_holes(cv::Mat& mask, int connectivity);

}  // namespace fragkit::imaging::detail
