// Private: per-component sums and the watershed split of touching fragments.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "fragkit/imaging/moments.hpp"
#include "fragkit/imaging/scan_analysis.hpp"

namespace fragkit::imaging::detail {

/// A labelled component: label in the label image, bounding box, moment sums relative
/// to (ox, oy).
struct Component {
  int label = 0;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< inclusive bounding box [px]
  int ox = 0, oy = 0;                  ///< origin of the sums [px]
  MomentSums sums;
};

/// Splits components at the saddles of their distance transform (marker-controlled
/// watershed, markers = maxima of dynamic >= split_tolerance_px). Split pieces get new
/// labels (written into `labels`) and replace their component in the list, in place.
std::vector<Component> split_touching(cv::Mat& labels, std::vector<Component> comps,
                                      const ScanParams& p);

}  // namespace fragkit::imaging::detail
