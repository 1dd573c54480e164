// Helpers shared by the imaging tests: binary test images and scratch paths.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "fragkit/imaging/grey_image.hpp"
#include "fragkit/imaging/scan_analysis.hpp"

namespace fragkit::imaging::test {

/// Scratch folder for this test binary (under FRAGKIT_TEST_TMP).
inline std::filesystem::path tmp_dir() {
  const std::filesystem::path d = std::filesystem::path(FRAGKIT_TEST_TMP) / "imaging";
  std::filesystem::create_directories(d);
  return d;
}

/// 8-bit image: 255 where inside(x, y), 0 elsewhere.
inline GreyImage binary_image(int w, int h, const std::function<bool(int, int)>& inside) {
  GreyImage g(w, h, 8);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) g.at(x, y) = inside(x, y) ? 255 : 0;
  return g;
}

/// Parameters for exact tests on noise-free binary images: fixed level 127, min area 1.
inline ScanParams exact_params() {
  ScanParams p;
  p.threshold_mode = ThresholdMode::fixed;
  p.fixed_level = 127;
  p.min_area_px = 1;
  return p;
}

/// Direct summation over the pixels where inside(x, y): area, centroid and the
/// unit-square second moments, for comparison with the library's run-length sums.
struct Direct {
  double n = 0, cx = 0, cy = 0, vxx = 0, vyy = 0, vxy = 0, I1 = 0, I2 = 0;
};
inline Direct direct_moments(int w, int h, const std::function<bool(int, int)>& inside) {
  Direct d;
  double sx = 0, sy = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (inside(x, y)) {
        d.n += 1;
        sx += x;
        sy += y;
      }
  d.cx = sx / d.n;
  d.cy = sy / d.n;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (inside(x, y)) {
        d.vxx += (x - d.cx) * (x - d.cx) / d.n;
        d.vyy += (y - d.cy) * (y - d.cy) / d.n;
        d.vxy += (x - d.cx) * (y - d.cy) / d.n;
      }
  d.vxx += 1.0 / 12;
  d.vyy += 1.0 / 12;
  const double m = 0.5 * (d.vxx + d.vyy),
               r = std::sqrt(0.25 * (d.vxx - d.vyy) * (d.vxx - d.vyy) + d.vxy * d.vxy);
  d.I1 = m + r;
  d.I2 = m - r;
  return d;
}

inline void write_file(const std::filesystem::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}
inline std::vector<std::uint8_t> read_file(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

}  // namespace fragkit::imaging::test
