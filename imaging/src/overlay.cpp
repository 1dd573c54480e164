#include "overlay.hpp"

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "decode.hpp"
#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"

namespace fragkit::imaging::detail {

void write_overlay(const cv::Mat& grey, int max_level, const cv::Mat& labels,
                   const std::vector<int>& fragment_of, const std::vector<Fragment>& fragments,
                   const std::filesystem::path& path) {
  cv::Mat g8, bgr;
  grey.convertTo(g8, CV_8U, 255.0 / max_level);
  cv::cvtColor(g8, bgr, cv::COLOR_GRAY2BGR);
  const cv::Vec3b inside(0, 200, 0), border(0, 0, 255), speck(0, 200, 255);  // BGR
  const auto frag = [&](int l) { return l > 0 ? fragment_of[static_cast<std::size_t>(l)] : -2; };
  // Outline: a component pixel with a 4-neighbour of another label (or the image edge).
  for (int y = 0; y < labels.rows; ++y) {
    const int* r = labels.ptr<int>(y);
    const int* up = y > 0 ? labels.ptr<int>(y - 1) : nullptr;
    const int* dn = y + 1 < labels.rows ? labels.ptr<int>(y + 1) : nullptr;
    cv::Vec3b* o = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const int l = r[x];
      if (l == 0) continue;
      const bool edge = !up || !dn || x == 0 || x + 1 == labels.cols || up[x] != l || dn[x] != l ||
                        r[x - 1] != l || r[x + 1] != l;
      if (!edge) continue;
      const int f = frag(l);
      o[x] = f < 0                                                   ? speck
             : fragments[static_cast<std::size_t>(f)].touches_border ? border
                                                                     : inside;
    }
  }
  const double font = std::max(0.35, std::min(labels.cols, labels.rows) / 2000.0);
  for (const Fragment& f : fragments) {
    const cv::Scalar colour = f.touches_border ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 255, 0);
    const std::string text = std::to_string(f.label) + (f.touches_border ? "B" : "");
    const cv::Point at(static_cast<int>(f.cx_px) + 2, static_cast<int>(f.cy_px) - 2);
    cv::putText(bgr, text, at, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(bgr, text, at, cv::FONT_HERSHEY_SIMPLEX, font, colour, 1, cv::LINE_AA);
  }
  std::vector<std::uint8_t> buf;
  if (!cv::imencode(".png", bgr, buf, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw Error::output(kComponent, path, "PNG encoding of the overlay failed");
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    f.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
    if (!f) throw Error::output(kComponent, path, "write failed");
  }
  out.commit();
}

}  // namespace fragkit::imaging::detail
