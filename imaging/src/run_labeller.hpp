// Private: one-pass connected components on the thresholded scan, by runs.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "split.hpp"
#include "threshold.hpp"

namespace fragkit::imaging::detail {

/// A horizontal run of fragment pixels [x0, x1) in row y, and its component label.
struct Run {
  int y, x0, x1, label;
};

struct RunLabelling {
  std::vector<Component> comps;  ///< index = label; comps[0] is the background (empty)
  std::vector<Run> runs;
};

/// Labels the pixels above `levels` in a single raster pass (run-length union-find,
/// as in Rosenfeld & Pfaltz 1966 with runs instead of pixels), adding each run to its
/// component's exact integer moment sums (absolute coordinates) on the way: no mask, no
/// label image, no second pass. Labels 1..n in raster order of each component's first
/// pixel (OpenCV's Spaghetti, working on 2-row blocks, may number them differently).
RunLabelling label_runs(const cv::Mat& grey, const RowLevels& levels, int connectivity);

/// The CV_32S label image of a run labelling (for the overlay and the watershed split).
cv::Mat paint_labels(const RunLabelling& rl, int rows, int cols);

}  // namespace fragkit::imaging::detail
