// Exact pixel areas and moments on binary images with known answers.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "fragkit/imaging/moments.hpp"
#include "fragkit/imaging/scan_analysis.hpp"
#include "test_support.hpp"

using namespace fragkit::imaging;
using namespace fragkit::imaging::test;

TEST_CASE("Moments: a 2 x 5 rectangle gives sqrt(I1/I2) = 2.5 with unit-square pixels",
          "[imaging][moments]") {
  // Pixel centres alone would give sqrt((25-1)/(4-1)) = 2.83 (scikit-image's convention).
  const auto inside = [](int x, int y) { return x >= 10 && x < 12 && y >= 20 && y < 25; };
  const ScanResult r = analyze_image(binary_image(40, 40, inside), 600, exact_params());
  REQUIRE(r.fragments.size() == 1);
  const Fragment& f = r.fragments[0];
  CHECK(f.area_px == 10);
  CHECK(f.cx_px == Approx(10.5).margin(1e-12));
  CHECK(f.cy_px == Approx(22.0).margin(1e-12));
  CHECK(f.I1_px2 == Approx(25.0 / 12).epsilon(1e-12));
  CHECK(f.I2_px2 == Approx(4.0 / 12).epsilon(1e-12));
  CHECK(f.sqrt_I1_I2 == Approx(2.5).epsilon(1e-12));
  CHECK_FALSE(f.touches_border);
}

TEST_CASE("Moments: an a x b rectangle has I = a^2/12, b^2/12 and sqrt(I1/I2) = a/b exactly",
          "[imaging][moments]") {
  const auto inside = [](int x, int y) { return x >= 3 && x < 33 && y >= 5 && y < 12; };  // 30 x 7
  const ScanResult r = analyze_image(binary_image(50, 20, inside), 600, exact_params());
  REQUIRE(r.fragments.size() == 1);
  CHECK(r.fragments[0].area_px == 210);
  CHECK(r.fragments[0].I1_px2 == Approx(900.0 / 12).epsilon(1e-12));
  CHECK(r.fragments[0].I2_px2 == Approx(49.0 / 12).epsilon(1e-12));
  CHECK(r.fragments[0].sqrt_I1_I2 == Approx(30.0 / 7).epsilon(1e-12));
}

TEST_CASE("Moments: a one-pixel fragment has area 1, I1 = I2 = 1/12, sqrt(I1/I2) = 1",
          "[imaging][moments]") {
  const ScanResult r = analyze_image(
      binary_image(9, 9, [](int x, int y) { return x == 4 && y == 6; }), 600, exact_params());
  REQUIRE(r.fragments.size() == 1);
  CHECK(r.fragments[0].area_px == 1);
  CHECK(r.fragments[0].cx_px == 4.0);
  CHECK(r.fragments[0].cy_px == 6.0);
  CHECK(r.fragments[0].I1_px2 == Approx(1.0 / 12).epsilon(1e-12));
  CHECK(r.fragments[0].I2_px2 == Approx(1.0 / 12).epsilon(1e-12));
  CHECK(r.fragments[0].sqrt_I1_I2 == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("Moments: a one-pixel-wide line of n pixels gives sqrt(I1/I2) = n",
          "[imaging][moments]") {
  const ScanResult r =
      analyze_image(binary_image(40, 5, [](int x, int y) { return y == 2 && x >= 5 && x < 22; }),
                    600, exact_params());
  REQUIRE(r.fragments.size() == 1);
  CHECK(r.fragments[0].area_px == 17);
  CHECK(r.fragments[0].sqrt_I1_I2 == Approx(17.0).epsilon(1e-12));
}

TEST_CASE("Moments: a digital disc is isotropic and matches pi r^2 and I = r^2/4",
          "[imaging][moments]") {
  const double r0 = 25, x0 = 40.3, y0 = 38.7;
  const auto inside = [&](int x, int y) {
    return (x - x0) * (x - x0) + (y - y0) * (y - y0) <= r0 * r0;
  };
  const Direct d = direct_moments(80, 80, inside);
  const ScanResult r = analyze_image(binary_image(80, 80, inside), 600, exact_params());
  REQUIRE(r.fragments.size() == 1);
  const Fragment& f = r.fragments[0];
  CHECK(f.area_px == static_cast<std::int64_t>(d.n));  // exact pixel count
  CHECK(f.cx_px == Approx(d.cx).epsilon(1e-12));
  CHECK(f.cy_px == Approx(d.cy).epsilon(1e-12));
  CHECK(f.I1_px2 == Approx(d.I1).epsilon(1e-10));
  CHECK(f.I2_px2 == Approx(d.I2).epsilon(1e-10));
  CHECK(f.area_px == Approx(std::numbers::pi * r0 * r0).epsilon(0.01));  // continuum disc
  CHECK(f.I1_px2 == Approx(r0 * r0 / 4).epsilon(0.01));
  CHECK(f.sqrt_I1_I2 == Approx(1.0).epsilon(0.005));
}

TEST_CASE("Moments: an ellipse and the same ellipse rotated by 30 degrees give sqrt(I1/I2) = a/b",
          "[imaging][moments]") {
  const double a = 36, b = 12, x0 = 60.2, y0 = 59.6;
  for (double angle_deg : {0.0, 30.0}) {
    const double t = angle_deg * std::numbers::pi / 180, c = std::cos(t), s = std::sin(t);
    const auto inside = [&](int x, int y) {
      const double u = c * (x - x0) + s * (y - y0), v = -s * (x - x0) + c * (y - y0);
      return u * u / (a * a) + v * v / (b * b) <= 1;
    };
    const Direct d = direct_moments(120, 120, inside);
    const ScanResult r = analyze_image(binary_image(120, 120, inside), 600, exact_params());
    REQUIRE(r.fragments.size() == 1);
    const Fragment& f = r.fragments[0];
    INFO("angle " << angle_deg);
    CHECK(f.area_px == static_cast<std::int64_t>(d.n));
    CHECK(f.I1_px2 == Approx(d.I1).epsilon(1e-10));
    CHECK(f.I2_px2 == Approx(d.I2).epsilon(1e-10));
    CHECK(f.I1_px2 == Approx(a * a / 4).epsilon(0.01));  // continuum ellipse: a^2/4, b^2/4
    CHECK(f.I2_px2 == Approx(b * b / 4).epsilon(0.02));
    CHECK(f.sqrt_I1_I2 == Approx(a / b).epsilon(0.01));
  }
}

TEST_CASE("Moments: run sums equal pixel-by-pixel sums", "[imaging][moments]") {
  MomentSums runs, pixels;
  runs.add_run(3, 2, 9);
  runs.add_run(4, 0, 1);
  for (int x = 2; x < 9; ++x) pixels.add_run(3, x, x + 1);
  pixels.add_run(4, 0, 1);
  CHECK(runs.n == pixels.n);
  CHECK(runs.sx == pixels.sx);
  CHECK(runs.sy == pixels.sy);
  CHECK(runs.sxx == pixels.sxx);
  CHECK(runs.syy == pixels.syy);
  CHECK(runs.sxy == pixels.sxy);
}

TEST_CASE("Components: corner-touching pixels are one fragment with 8- and two with 4-connectivity",
          "[imaging][components]") {
  const auto inside = [](int x, int y) { return (x == 3 && y == 3) || (x == 4 && y == 4); };
  ScanParams p = exact_params();
  CHECK(analyze_image(binary_image(10, 10, inside), 600, p).fragments.size() == 1);
  p.connectivity = 4;
  CHECK(analyze_image(binary_image(10, 10, inside), 600, p).fragments.size() == 2);
}

TEST_CASE("Components: border fragments are flagged and kept, specks dropped and counted",
          "[imaging][components]") {
  const auto inside = [](int x, int y) {
    return (x < 6 && y >= 10 && y < 16) ||                       // 36 px at the left edge
           (x >= 20 && x < 30 && y >= 20 && y < 30) ||           // 100 px inside
           (x == 40 && y == 5) || (x == 45 && y >= 5 && y < 8);  // specks of 1 and 3 px
  };
  ScanParams p = exact_params();
  p.min_area_px = 5;
  const ScanResult r = analyze_image(binary_image(50, 40, inside), 600, p);
  REQUIRE(r.fragments.size() == 2);
  CHECK(r.fragments[0].touches_border);
  CHECK(r.fragments[0].area_px == 36);
  CHECK_FALSE(r.fragments[1].touches_border);
  CHECK(r.n_border == 1);
  CHECK(r.n_specks == 2);
  CHECK(r.speck_area_px == 4);
  CHECK(r.speck_w32_px == Approx(1.0 + std::pow(3.0, 1.5)));
  CHECK(r.min_area_px == 5);
  CHECK(r.fragments[0].label == 1);
  CHECK(r.fragments[1].label == 2);
}

TEST_CASE("Components: fill_holes adds the enclosed background of a ring",
          "[imaging][components]") {
  const auto ring = [](int x, int y) {
    const int r2 = (x - 20) * (x - 20) + (y - 20) * (y - 20);
    return r2 <= 15 * 15 && r2 > 6 * 6;
  };
  const auto disc = [](int x, int y) {
    return (x - 20) * (x - 20) + (y - 20) * (y - 20) <= 15 * 15;
  };
  ScanParams p = exact_params();
  const Direct dr = direct_moments(41, 41, ring), dd = direct_moments(41, 41, disc);
  CHECK(analyze_image(binary_image(41, 41, ring), 600, p).fragments.at(0).area_px ==
        static_cast<std::int64_t>(dr.n));
  p.fill_holes = true;
  CHECK(analyze_image(binary_image(41, 41, ring), 600, p).fragments.at(0).area_px ==
        static_cast<std::int64_t>(dd.n));
}

TEST_CASE("Split: two overlapping discs become two pieces, area conserved, an ellipse stays whole",
          "[imaging][split]") {
  const auto pair = [](int x, int y) {
    return (x - 30) * (x - 30) + (y - 30) * (y - 30) <= 18 * 18 ||
           (x - 58) * (x - 58) + (y - 32) * (y - 32) <= 14 * 14;
  };
  ScanParams p = exact_params();
  p.split_touching = true;
  const Direct d = direct_moments(90, 60, pair);
  const ScanResult r = analyze_image(binary_image(90, 60, pair), 600, p);
  REQUIRE(r.fragments.size() == 2);
  CHECK(r.fragments[0].area_px + r.fragments[1].area_px == static_cast<std::int64_t>(d.n));
  // Each piece is its disc up to the lens they share (lens area ~ 50 px here).
  const Direct d1 = direct_moments(
      90, 60, [](int x, int y) { return (x - 30) * (x - 30) + (y - 30) * (y - 30) <= 18 * 18; });
  const Direct d2 = direct_moments(
      90, 60, [](int x, int y) { return (x - 58) * (x - 58) + (y - 32) * (y - 32) <= 14 * 14; });
  const auto big = std::max(r.fragments[0].area_px, r.fragments[1].area_px);
  const auto small = std::min(r.fragments[0].area_px, r.fragments[1].area_px);
  CHECK(big == Approx(d1.n).epsilon(0.05));
  CHECK(small == Approx(d2.n).epsilon(0.08));
  CHECK(analyze_image(binary_image(90, 60, pair), 600, exact_params()).fragments.size() == 1);

  const auto ellipse = [](int x, int y) {
    return (x - 45) * (x - 45) / (36.0 * 36) + (y - 30) * (y - 30) / (12.0 * 12) <= 1;
  };
  CHECK(analyze_image(binary_image(90, 60, ellipse), 600, p).fragments.size() == 1);
}
