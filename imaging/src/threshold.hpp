// Private: background model and foreground mask (automatic or fixed threshold).
#pragma once

#include "fragkit/imaging/scan_analysis.hpp"

#include <opencv2/core.hpp>

namespace fragkit::imaging::detail {

/// What the thresholding found, for the ScanResult.
struct ThresholdInfo {
  double threshold_level = 0;
  double background_level = 0;
  double noise_sigma = 0;
  double fragment_contrast = 0;
};

/// grey: CV_8UC1 or CV_16UC1 (levels up to max_level). Returns a CV_8UC1 mask (255 = fragment).
cv::Mat foreground_mask(const cv::Mat& grey, int max_level, const ScanParams& p, ThresholdInfo& info);

/// Fills background regions not connected to the image border (holes in fragments).
void fill_holes(cv::Mat& mask, int connectivity);

}  // namespace fragkit::imaging::detail
