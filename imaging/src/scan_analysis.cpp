#include "fragkit/imaging/scan_analysis.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "decode.hpp"
#include "fragkit/error.hpp"
#include "fragkit/imaging/moments.hpp"
#include "overlay.hpp"
#include "run_labeller.hpp"
#include "split.hpp"
#include "threshold.hpp"

namespace fragkit::imaging {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

ScanResult analyze_mat(const cv::Mat& scan, int max_level, double dpi, const ScanParams& p) {
  const auto t0 = Clock::now();
  cv::Mat inverted;
  if (p.invert) cv::subtract(cv::Scalar::all(max_level), scan, inverted);
  const cv::Mat& grey = p.invert ? inverted : scan;
  ScanResult res;
  res.width = grey.cols;
  res.height = grey.rows;
  res.bit_depth = grey.depth() == CV_16U ? 16 : 8;
  res.dpi = dpi;
  res.pixel_size_m = 0.0254 / dpi;  // 25.4 mm per inch
  res.threshold_mode = p.threshold_mode;
  res.min_area_px = p.min_area_px;

  detail::ThresholdInfo info;
  const detail::RowLevels levels = detail::foreground_levels(grey, max_level, p, info);
  res.threshold_level = info.threshold_level;
  res.background_level = info.background_level;
  res.noise_sigma = info.noise_sigma;
  res.fragment_contrast = info.fragment_contrast;
  res.seconds_threshold = seconds_since(t0);
  const auto t1 = Clock::now();

  cv::Mat labels;
  std::vector<detail::Component> comps;
  const bool need_labels = p.split_touching || !p.overlay_path.empty();
  if (p.labeller == Labeller::runs && !p.fill_holes) {
    detail::RunLabelling rl = detail::label_runs(grey, levels, p.connectivity);
    res.seconds_label = seconds_since(t1);
    if (need_labels) labels = detail::paint_labels(rl, grey.rows, grey.cols);
    comps = std::move(rl.comps);
  } else {
    cv::Mat mask = detail::foreground_mask(grey, levels);
    if (p.fill_holes) detail::fill_holes(mask, p.connectivity);
    cv::Mat stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, p.connectivity,
                                                   CV_32S, cv::CCL_DEFAULT);
    res.seconds_label = seconds_since(t1);
    const auto t2 = Clock::now();
    comps.resize(static_cast<std::size_t>(n));
    for (int l = 1; l < n; ++l) {
      auto& c = comps[static_cast<std::size_t>(l)];
      c.label = l;
      c.x0 = c.ox = stats.at<int>(l, cv::CC_STAT_LEFT);
      c.y0 = c.oy = stats.at<int>(l, cv::CC_STAT_TOP);
      c.x1 = c.x0 + stats.at<int>(l, cv::CC_STAT_WIDTH) - 1;
      c.y1 = c.y0 + stats.at<int>(l, cv::CC_STAT_HEIGHT) - 1;
    }
    // OpenCV's labelling returns no second moments: one sweep of the label image adds
    // each run of equal labels to its component's integer sums.
    for (int y = 0; y < labels.rows; ++y) {
      const int* r = labels.ptr<int>(y);
      for (int x = 0; x < labels.cols;) {
        const int l = r[x];
        int e = x + 1;
        while (e < labels.cols && r[e] == l) ++e;
        if (l > 0) {
          auto& c = comps[static_cast<std::size_t>(l)];
          c.sums.add_run(y - c.oy, x - c.ox, e - c.ox);
        }
        x = e;
      }
    }
    res.seconds_moments = seconds_since(t2);
  }
  if (p.split_touching) comps = detail::split_touching(labels, std::move(comps), p);

  int max_label = 0;
  for (const auto& c : comps) max_label = std::max(max_label, c.label);
  std::vector<int> fragment_of(static_cast<std::size_t>(max_label) + 1, -1);
  for (const auto& c : comps) {
    if (c.label == 0 || c.sums.n == 0) continue;
    if (c.sums.n < p.min_area_px) {
      ++res.n_specks;
      res.speck_area_px += c.sums.n;
      res.speck_w32_px += std::pow(double(c.sums.n), 1.5);
      continue;
    }
    const Shape s = shape_from_sums(c.sums, c.ox, c.oy);
    Fragment f;
    f.label = static_cast<std::int64_t>(res.fragments.size()) + 1;
    f.area_px = c.sums.n;
    f.cx_px = s.cx_px;
    f.cy_px = s.cy_px;
    f.I1_px2 = s.I1_px2;
    f.I2_px2 = s.I2_px2;
    f.sqrt_I1_I2 = s.sqrt_I1_I2;
    f.bbox_x = c.x0;
    f.bbox_y = c.y0;
    f.bbox_w = c.x1 - c.x0 + 1;
    f.bbox_h = c.y1 - c.y0 + 1;
    f.touches_border = c.x0 == 0 || c.y0 == 0 || c.x1 == grey.cols - 1 || c.y1 == grey.rows - 1;
    res.n_border += f.touches_border;
    fragment_of[static_cast<std::size_t>(c.label)] = static_cast<int>(res.fragments.size());
    res.fragments.push_back(f);
  }
  res.seconds_analysis = seconds_since(t0);
  if (!p.overlay_path.empty())
    detail::write_overlay(scan, max_level, labels, fragment_of, res.fragments, p.overlay_path);
  return res;
}

}  // namespace

const char* to_string(ThresholdMode m) { return m == ThresholdMode::fixed ? "fixed" : "auto"; }

void ScanParams::validate() const {
  const char* o = "ScanParams";
  if (!(dpi >= 0) || !std::isfinite(dpi))
    throw Error::parameter(o, "dpi", dpi, "dpi > 0, or 0 to read the file's tag");
  if (threshold_mode == ThresholdMode::fixed && !(fixed_level >= 0 && std::isfinite(fixed_level)))
    throw Error::parameter(o, "fixed_level", fixed_level, "0 <= fixed_level <= 65535");
  if (!(edge_fraction > 0 && edge_fraction < 1))
    throw Error::parameter(o, "edge_fraction", edge_fraction, "0 < edge_fraction < 1");
  if (!(noise_sigmas >= 0 && std::isfinite(noise_sigmas)))
    throw Error::parameter(o, "noise_sigmas", noise_sigmas, "noise_sigmas >= 0");
  if (block_px < 4)
    throw Error::parameter(o, "block_px", std::to_string(block_px), "block_px >= 4");
  if (connectivity != 4 && connectivity != 8)
    throw Error::parameter(o, "connectivity", std::to_string(connectivity),
                           "connectivity is 4 or 8");
  if (min_area_px < 1)
    throw Error::parameter(o, "min_area_px", std::to_string(min_area_px), "min_area_px >= 1");
  if (!(split_tolerance_px > 0))
    throw Error::parameter(o, "split_tolerance_px", split_tolerance_px, "split_tolerance_px > 0");
}

ScanResult analyze_image(const GreyImage& image, double dpi, const ScanParams& params) {
  params.validate();
  if (!(dpi > 0) || !std::isfinite(dpi))
    throw Error::parameter("analyze_image", "dpi", dpi, "dpi > 0");
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != std::size_t(image.width) * std::size_t(image.height))
    throw Error::data(detail::kComponent,
                      fmt::format("image of {} x {} pixels holds {} samples; expected a non-empty "
                                  "image with width*height samples",
                                  image.width, image.height, image.pixels.size()));
  if (image.bit_depth != 8 && image.bit_depth != 16)
    throw Error::parameter("GreyImage", "bit_depth", std::to_string(image.bit_depth), "8 or 16");
  ScanResult r = analyze_mat(detail::view(image), image.max_level(), dpi, params);
  r.dpi_source = "caller";
  return r;
}

ScanResult analyze_file(const std::filesystem::path& path, const ScanParams& params) {
  params.validate();
  const auto t0 = Clock::now();
  detail::Decoded d = detail::decode_file(path, params.max_pixels);
  const double t_decode = seconds_since(t0);
  double dpi = params.dpi;
  std::string source = "--dpi";
  if (dpi <= 0) {
    if (!d.tag)
      throw Error::bad_file(detail::kComponent, path,
                            "the scan has no resolution tag (TIFF XResolution/ResolutionUnit, PNG "
                            "pHYs or JPEG JFIF density) and no --dpi was given; pass --dpi N");
    dpi = d.tag->dpi;
    source = d.tag->source;
  }
  ScanResult r = analyze_mat(d.grey, d.grey.depth() == CV_16U ? 65535 : 255, dpi, params);
  r.path = path;
  r.name = path.stem().string();
  r.dpi_source = source;
  r.seconds_decode = t_decode;
  return r;
}

}  // namespace fragkit::imaging
