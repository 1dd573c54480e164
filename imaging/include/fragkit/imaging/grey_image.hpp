// A plain greyscale image (8- or 16-bit samples held as uint16), so that the public
// imaging API needs no OpenCV include.
#pragma once

#include <cstdint>
#include <vector>

namespace fragkit::imaging {

/// Row-major grey image, x to the right, y down. Samples are grey levels in
/// [0, 2^bit_depth - 1]; fragments are bright on a dark background (paper: white spots
/// on black).
struct GreyImage {
  int width = 0;                      ///< columns [pixels]
  int height = 0;                     ///< rows [pixels]
  int bit_depth = 8;                  ///< 8 or 16
  std::vector<std::uint16_t> pixels;  ///< width*height samples, row y at y*width

  GreyImage() = default;
  /// A width x height image filled with `value`.
  GreyImage(int w, int h, int depth = 8, std::uint16_t value = 0)
      : width(w),
        height(h),
        bit_depth(depth),
        pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), value) {}

  std::uint16_t& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  std::uint16_t at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
  /// Largest representable level: 255 or 65535.
  std::uint16_t max_level() const { return bit_depth == 16 ? 65535 : 255; }
};

}  // namespace fragkit::imaging
