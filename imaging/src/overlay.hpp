// Private: the overlay image of a scan (outlines, numbers, border fragments marked).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "fragkit/imaging/scan_analysis.hpp"

namespace fragkit::imaging::detail {

/// labels: CV_32S component image; fragment_of[label] = index into `fragments` or -1
/// (background, specks). Writes a colour PNG through a temporary name.
void write_overlay(const cv::Mat& grey, int max_level, const cv::Mat& labels,
                   const std::vector<int>& fragment_of, const std::vector<Fragment>& fragments,
                   const std::filesystem::path& path);

}  // namespace fragkit::imaging::detail
