// Error against run time: one generated scan at 2400 dpi, downsampled (area average) to
// 1200, 600 and 300 dpi; per resolution the analysis time and the drift of the
// fragment count, total area, total mass and the power-law exponent of the masses.
// usage: bench_imaging_resolution
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "fragkit/imaging/batch.hpp"
#include "fragkit/imaging/scan_analysis.hpp"
#include "fragkit/imaging/synthetic_scan.hpp"

int main() {
  using namespace fragkit::imaging;
  SyntheticScanParams gp;
  gp.width_px = 4000;
  gp.height_px = 3000;
  gp.n_fragments = 1500;
  gp.min_radius_px = 4;  // 4 px at 2400 dpi = 0.5 px at 300 dpi
  gp.max_radius_px = 120;
  gp.n_touching_pairs = 0;
  gp.n_border = 0;
  gp.seed = 9;
  const SyntheticScan s = generate_scan(gp);
  double true_area_px = 0;
  for (const auto& t : s.truth) true_area_px += double(t.area_px);
  const double px0 = 0.0254 / 2400;
  const double rho = 900, shape = 4 / (3 * std::sqrt(std::numbers::pi));  // polypropylene spheres
  // Exponent reference: masses above the mass of a 40-px fragment at 300 dpi (MLE of a
  // pure power law, tau = 1 + n / sum ln(m/m_min), Clauset et al. 2009 Eq. 3.1).
  const double m_min = shape * rho * std::pow(40 * std::pow(0.0254 / 300, 2), 1.5);
  fmt::print("truth: {} components, area {:.6g} m^2\n", s.truth.size(), true_area_px * px0 * px0);
  fmt::print("{:>6} {:>10} {:>8} {:>12} {:>12} {:>12} {:>14}\n", "dpi", "time[s]", "frags",
             "area drift", "mass drift", "tau(>m_min)", "tau drift");
  cv::Mat full(s.image.height, s.image.width, CV_16UC1,
               const_cast<std::uint16_t*>(s.image.pixels.data())),
      g8;
  full.convertTo(g8, CV_8U);
  double area0 = 0, mass0 = 0, tau0 = 0;
  for (int f : {1, 2, 4, 8}) {
    cv::Mat small;
    if (f == 1)
      small = g8;
    else
      cv::resize(g8, small, cv::Size(g8.cols / f, g8.rows / f), 0, 0, cv::INTER_AREA);
    GreyImage img(small.cols, small.rows, 8);
    for (int y = 0; y < small.rows; ++y)
      for (int x = 0; x < small.cols; ++x) img.at(x, y) = small.at<std::uint8_t>(y, x);
    const double dpi = 2400.0 / f;
    ScanParams p;
    p.min_area_px = 2;
    const auto t0 = std::chrono::steady_clock::now();
    ScanResult r = analyze_image(img, dpi, p);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MassCalibration cal;
    cal.density_kg_m3 = rho;
    cal.shape_factor = shape;
    const auto t = build_table({r}, cal, "resolution bench");
    double area = 0, mass = 0, sum_log = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      area += t.area_m2[i];
      mass += t.mass[i];
      if (t.mass[i] >= m_min) {
        sum_log += std::log(t.mass[i] / m_min);
        ++n;
      }
    }
    const double tau = 1 + double(n) / sum_log, tau_err = (tau - 1) / std::sqrt(double(n));
    if (f == 1) {
      area0 = area;
      mass0 = mass;
      tau0 = tau;
    }
    fmt::print("{:>6.0f} {:>10.4f} {:>8} {:>11.3f}% {:>11.3f}% {:>6.3f}+-{:.3f} {:>13.3f}\n", dpi,
               secs, t.size(), 100 * (area / area0 - 1), 100 * (mass / mass0 - 1), tau, tau_err,
               tau - tau0);
  }
  fmt::print(
      "drifts relative to 2400 dpi; true total area differs from the 2400 dpi result by {:.3f}%\n",
      100 * (area0 / (true_area_px * px0 * px0) - 1));
  return 0;
}
