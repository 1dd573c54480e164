// Private: file -> OpenCV grey matrix (8U or 16U) with its resolution tag.
#pragma once

#include <opencv2/core.hpp>

#include "fragkit/imaging/image_io.hpp"

namespace fragkit::imaging::detail {

inline constexpr const char* kComponent = "imaging";

struct Decoded {
  cv::Mat grey;  ///< CV_8UC1 or CV_16UC1
  std::optional<ResolutionTag> tag;
};

/// Reads the file, checks signature, size and truncation, decodes without depth loss.
Decoded decode_file(const std::filesystem::path& path, std::uint64_t max_pixels);

/// A CV_16UC1 header over the image's samples (no copy; the image must outlive it).
cv::Mat view(const GreyImage& image);
/// Copies an 8U/16U single-channel matrix into a GreyImage.
GreyImage to_grey_image(const cv::Mat& m);

}  // namespace fragkit::imaging::detail
