// Automatic threshold on generated scans with exact ground truth, and extreme inputs.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <tuple>

#include "fragkit/imaging/scan_analysis.hpp"
#include "fragkit/imaging/synthetic_scan.hpp"
#include "test_support.hpp"

using namespace fragkit::imaging;
using namespace fragkit::imaging::test;

namespace {

// Tolerances met on generated scans (blur <= 1 px, noise <= 2 % of full scale, gradient
// <= 30 %), measured over seeds 1-10: the loss at sharp polygon corners under blur
// dominates, so small fragments get the wider bounds.
struct Tolerance {
  std::int64_t min_area;
  double area_rel, shape_rel;
};
constexpr Tolerance kTol[] = {{1000, 0.01, 0.015}, {100, 0.08, 0.12}, {30, 0.20, 0.20}};

struct Match {
  int missing = 0, duplicated = 0, spurious = 0, matched = 0;
  double w32_true = 0, w32_found = 0;
};

// Every true component of >= 10 px must match exactly one fragment (centroids within
// 1 px + 10 % of the size) and every fragment one true component.
Match compare(const SyntheticScan& s, const ScanResult& r, bool per_fragment = true) {
  Match m;
  std::vector<int> hits(r.fragments.size(), 0);
  for (const TruthComponent& t : s.truth) {
    int best = -1;
    double bd = 1e300;
    for (std::size_t i = 0; i < r.fragments.size(); ++i) {
      const double d = std::hypot(r.fragments[i].cx_px - t.cx_px, r.fragments[i].cy_px - t.cy_px);
      if (d < bd) {
        bd = d;
        best = static_cast<int>(i);
      }
    }
    if (best < 0 || bd > 1.0 + 0.1 * std::sqrt(double(t.area_px))) {
      if (t.area_px >= 10) ++m.missing;
      continue;
    }
    ++hits[static_cast<std::size_t>(best)];
    const Fragment& f = r.fragments[static_cast<std::size_t>(best)];
    ++m.matched;
    m.w32_true += std::pow(double(t.area_px), 1.5);
    m.w32_found += std::pow(double(f.area_px), 1.5);
    CHECK(f.touches_border == t.touches_border);
    // Slivers (equivalent minor semi-axis sqrt(w / (pi sqrt(I1/I2))) < 2.5 px) lose a
    // large share of their pixels to a 1-px blur and are held to no area/shape bound.
    const double minor = std::sqrt(double(t.area_px) / (3.14159265358979 * t.sqrt_I1_I2));
    for (const Tolerance& tol : kTol)
      if (per_fragment && t.area_px >= tol.min_area && minor >= 2.5) {
        INFO("true component " << t.id << " area " << t.area_px << " found " << f.area_px
                               << ", sqrt(I1/I2) " << t.sqrt_I1_I2 << " found " << f.sqrt_I1_I2);
        CHECK(std::abs(double(f.area_px - t.area_px)) <= tol.area_rel * double(t.area_px));
        CHECK(std::abs(f.sqrt_I1_I2 - t.sqrt_I1_I2) <= tol.shape_rel * t.sqrt_I1_I2);
        break;
      }
  }
  for (int h : hits) {
    if (h == 0) ++m.spurious;
    if (h > 1) ++m.duplicated;
  }
  return m;
}

void check_scan(const SyntheticScanParams& gp, bool check_mass = true, double* area_ratio = nullptr,
                ScanResult* out = nullptr, bool per_fragment = true) {
  const SyntheticScan s = generate_scan(gp);
  const ScanResult r = analyze_image(s.image, 600, ScanParams{});
  if (out) *out = r;
  if (area_ratio) {
    double a_true = 0, a_found = 0;
    for (const auto& t : s.truth) a_true += double(t.area_px);
    for (const auto& f : r.fragments) a_found += double(f.area_px);
    *area_ratio = a_found / a_true;
  }
  const Match m = compare(s, r, per_fragment);
  // Lost: only components under 10 px (blurred below the threshold); spurious: a sliver
  // broken in two by the blur, at most 1 in 1000 true components.
  const int n_true = static_cast<int>(s.truth.size());
  CHECK(m.missing == 0);
  CHECK(m.duplicated == 0);
  CHECK(m.spurious <= n_true / 1000);
  CHECK(m.matched >= n_true - std::max(2, n_true / 500));
  // Recovered mass, m ~ w^(3/2): within 1 % of the truth when large fragments carry the
  // mass, as in the generator's default size range (measured 0.01-0.07 %, seeds 1-10).
  if (check_mass) CHECK(m.w32_found == Approx(m.w32_true).epsilon(0.01));
}

}  // namespace

TEST_CASE("Threshold: generated scans, every true fragment found once within the stated tolerances",
          "[imaging][threshold]") {
  for (std::uint64_t seed : {1, 2, 3}) {
    SyntheticScanParams gp;
    gp.seed = seed;
    INFO("seed " << seed);
    check_scan(gp);
  }
}

namespace {
// The hard case for the automatic threshold: background 10-40 grey levels (8-bit), fragment
// levels 190-245 (each its own), 0.8 px blur, neighbours 2 px apart.
SyntheticScanParams hard_scan(std::uint64_t seed, int bits, double noise) {
  SyntheticScanParams gp;
  gp.seed = seed;
  gp.width_px = 1200;
  gp.height_px = 900;
  gp.bit_depth = bits;
  gp.n_fragments = 120;
  gp.gap_px = 2;
  gp.background = 25.0 / 255;
  gp.gradient = 30.0 / 255 * 1.1;  // across the diagonal: 10-40 within the frame
  gp.fragment = 220.0 / 255;       // above background: 190-245 absolute
  gp.fragment_min = 165.0 / 255;
  gp.blur_sigma_px = 0.8;
  gp.noise_sigma = noise;
  return gp;
}
}  // namespace

TEST_CASE(
    "Threshold: noise-free, quantisation-only and heavy-noise scans keep the threshold off the "
    "background",
    "[imaging][threshold]") {
  // 16-bit without noise (no noise at all), 8-bit without noise (quantisation only), 8-bit
  // with 4 % noise (10 grey levels). Every fragment found once (neighbours 2 px apart not
  // merged), total area within 2 % of the truth; the per-fragment tolerances (stated for
  // noise <= 2 %) hold without noise.
  for (auto [bits, noise] : {std::pair{16, 0.0}, std::pair{8, 0.0}, std::pair{8, 0.04}}) {
    for (std::uint64_t seed : {1, 2}) {
      INFO("bits " << bits << " noise " << noise << " seed " << seed);
      double ratio = 0;
      ScanResult r;
      check_scan(hard_scan(seed, bits, noise), true, &ratio, &r, noise == 0);
      INFO("threshold " << r.threshold_level << " contrast " << r.fragment_contrast << " noise "
                        << r.noise_sigma);
      CHECK(ratio == Approx(1).epsilon(0.02));
      const double full = bits == 16 ? 65535 : 255;
      CHECK(r.fragment_contrast >= 165.0 / 255 * full);
      CHECK(r.threshold_level >= 0.4 * 165.0 / 255 * full);
    }
  }
}

TEST_CASE(
    "Threshold: a page of small blurred fragments finds the fragment level, not the edge levels",
    "[imaging][threshold]") {
  // Discs of 2.5-4 px radius under a 1 px blur: most pixels are partial edge pixels, so the
  // mode of everything above the noise sits at the low edge levels.
  SyntheticScanParams gp;
  gp.seed = 3;
  gp.width_px = 1000;
  gp.height_px = 800;
  gp.n_fragments = 1500;
  gp.min_radius_px = 2.5;
  gp.max_radius_px = 4;
  gp.elongated_fraction = 0;
  gp.n_touching_pairs = 0;
  gp.n_border = 0;
  gp.n_dust = 0;
  gp.background = 0.05;
  gp.fragment = 0.85;
  gp.gap_px = 4;
  const SyntheticScan s = generate_scan(gp);
  const ScanResult r = analyze_image(s.image, 600, ScanParams{});
  double a_true = 0, a_found = 0;
  for (const auto& t : s.truth) a_true += double(t.area_px);
  for (const auto& f : r.fragments) a_found += double(f.area_px);
  INFO("threshold " << r.threshold_level << " contrast " << r.fragment_contrast);
  CHECK(r.fragment_contrast >= 0.8 * 0.85 * 255);
  // small convex pieces shrink under the blur at the halfway level (measured 3.4 %)
  CHECK(a_found / a_true == Approx(1).epsilon(0.05));
  CHECK(double(r.fragments.size()) >= 0.99 * double(s.truth.size()));
  CHECK(r.fragments.size() <= s.truth.size());
}

TEST_CASE("Threshold: strong gradient (30 %) and doubled noise", "[imaging][threshold]") {
  SyntheticScanParams gp;
  gp.seed = 4;
  gp.gradient = 0.3;
  gp.noise_sigma = 0.02;
  check_scan(gp);
}

TEST_CASE("Threshold: 16-bit scan gives the same fragments as its 8-bit twin",
          "[imaging][threshold]") {
  SyntheticScanParams gp;
  gp.seed = 5;
  gp.bit_depth = 16;
  check_scan(gp);
  const SyntheticScan s16 = generate_scan(gp);
  gp.bit_depth = 8;
  const SyntheticScan s8 = generate_scan(gp);
  CHECK(analyze_image(s16.image, 600, ScanParams{}).fragments.size() ==
        analyze_image(s8.image, 600, ScanParams{}).fragments.size());
}

TEST_CASE("Threshold: a scan with few fragments covering ~1 % of the area",
          "[imaging][threshold]") {
  SyntheticScanParams gp;
  gp.seed = 6;
  gp.n_fragments = 3;
  gp.max_radius_px = 15;
  gp.n_touching_pairs = 0;
  gp.n_border = 0;
  check_scan(gp, false);  // a few mid-size pieces: per-fragment tolerances, not the 1 % on mass
}

TEST_CASE("Threshold: an empty scan (noise and gradient) gives no fragments",
          "[imaging][threshold][extreme]") {
  // Dust is left out here: on a scan without fragments nothing sets the fragment level,
  // the threshold falls back to noise_sigmas * sigma and a bright speck that exceeds it
  // over min_area_px pixels is reported, as a small fragment would be.
  SyntheticScanParams gp;
  gp.seed = 7;
  gp.n_fragments = 0;
  gp.n_touching_pairs = 0;
  gp.n_border = 0;
  gp.n_dust = 0;
  gp.noise_sigma = 0.02;
  gp.gradient = 0.3;
  const SyntheticScan s = generate_scan(gp);
  REQUIRE(s.truth.empty());
  const ScanResult r = analyze_image(s.image, 600, ScanParams{});
  CHECK(r.fragments.empty());
  CHECK(r.threshold_level >= 6 * r.noise_sigma);
  CHECK(r.noise_sigma == Approx(0.02 * 255).epsilon(0.1));  // the noise it was given
  // A global Otsu threshold (no flattening) on the same scan splits the gradient and noise.
  ScanParams otsu = exact_params();
  std::vector<double> hist(256, 0);
  for (auto v : s.image.pixels) hist[v] += 1;
  double best = -1, total = double(s.image.pixels.size()), sum_all = 0;
  for (int i = 0; i < 256; ++i) sum_all += i * hist[i];
  double w0 = 0, s0 = 0;
  for (int t = 0; t < 255; ++t) {
    w0 += hist[t];
    s0 += t * hist[t];
    if (w0 == 0 || w0 == total) continue;
    const double m0 = s0 / w0, m1 = (sum_all - s0) / (total - w0);
    const double between = w0 * (total - w0) * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      otsu.fixed_level = t;
    }
  }
  otsu.min_area_px = 5;
  CHECK(analyze_image(s.image, 600, otsu).fragments.size() > 0);
}

TEST_CASE("Threshold: dust specks of 1-3 px stay below the detection limit beside fragments",
          "[imaging][threshold]") {
  SyntheticScanParams gp;
  gp.seed = 8;
  gp.n_dust = 200;
  const SyntheticScan s = generate_scan(gp);
  const ScanResult r = analyze_image(s.image, 600, ScanParams{});
  const Match m = compare(s, r);
  CHECK(m.spurious == 0);
  CHECK(m.missing == 0);
}

TEST_CASE("Threshold: extreme images (all white, all black, 1 x 1) are valid results",
          "[imaging][threshold][extreme]") {
  CHECK(analyze_image(GreyImage(64, 48, 8, 255), 600, ScanParams{}).fragments.empty());
  CHECK(analyze_image(GreyImage(64, 48, 16, 0), 600, ScanParams{}).fragments.empty());
  CHECK(analyze_image(GreyImage(1, 1, 8, 200), 600, ScanParams{}).fragments.empty());
  // With a fixed level the 1 x 1 image is one fragment of one pixel at the border.
  ScanParams p = exact_params();
  const ScanResult r = analyze_image(GreyImage(1, 1, 8, 200), 600, p);
  REQUIRE(r.fragments.size() == 1);
  CHECK(r.fragments[0].area_px == 1);
  CHECK(r.fragments[0].touches_border);
}

TEST_CASE("Threshold: bad parameters name the field, value and rule", "[imaging][errors]") {
  ScanParams p;
  p.connectivity = 6;
  CHECK_THROWS_WITH(analyze_image(GreyImage(4, 4), 600, p),
                    "ScanParams::connectivity = 6. Violated constraint: connectivity is 4 or 8");
  p = ScanParams{};
  p.min_area_px = 0;
  CHECK_THROWS_WITH(analyze_image(GreyImage(4, 4), 600, p), Catch::Contains("min_area_px = 0"));
  p = ScanParams{};
  p.edge_fraction = 1.5;
  CHECK_THROWS_WITH(analyze_image(GreyImage(4, 4), 600, p),
                    Catch::Contains("0 < edge_fraction < 1"));
  CHECK_THROWS_WITH(analyze_image(GreyImage(4, 4), 0, ScanParams{}), Catch::Contains("dpi = 0"));
  GreyImage bad(4, 4);
  bad.pixels.pop_back();
  CHECK_THROWS_WITH(analyze_image(bad, 600, ScanParams{}), Catch::Contains("holds 15 samples"));
}

TEST_CASE("Labelling: the one-pass run labeller and OpenCV's labelling give identical fragments",
          "[imaging][components]") {
  for (int connectivity : {8, 4}) {
    for (std::uint64_t seed : {1, 2}) {
      SyntheticScanParams gp;
      gp.seed = seed;
      gp.n_dust = 100;
      const SyntheticScan s = generate_scan(gp);
      ScanParams a, b;
      a.connectivity = b.connectivity = connectivity;
      a.min_area_px = b.min_area_px = 1;
      a.labeller = Labeller::runs;
      b.labeller = Labeller::opencv;
      ScanResult ra = analyze_image(s.image, 600, a), rb = analyze_image(s.image, 600, b);
      INFO("connectivity " << connectivity << ", seed " << seed);
      REQUIRE(ra.fragments.size() == rb.fragments.size());
      // The run labeller numbers in raster order of the first pixel (so the top row,
      // bbox_y, never decreases with the label); OpenCV's Spaghetti scans 2-row blocks
      // and numbers differently, so both are compared in one geometric order.
      for (std::size_t i = 1; i < ra.fragments.size(); ++i)
        CHECK(ra.fragments[i - 1].bbox_y <= ra.fragments[i].bbox_y);
      const auto order = [](ScanResult& r) {
        std::sort(r.fragments.begin(), r.fragments.end(), [](const Fragment& p, const Fragment& q) {
          return std::tie(p.bbox_y, p.bbox_x, p.area_px) < std::tie(q.bbox_y, q.bbox_x, q.area_px);
        });
      };
      order(ra);
      order(rb);
      for (std::size_t i = 0; i < ra.fragments.size(); ++i) {
        const Fragment &fa = ra.fragments[i], &fb = rb.fragments[i];
        CHECK(fa.area_px == fb.area_px);
        CHECK(fa.bbox_x == fb.bbox_x);
        CHECK(fa.bbox_y == fb.bbox_y);
        CHECK(fa.bbox_w == fb.bbox_w);
        CHECK(fa.bbox_h == fb.bbox_h);
        CHECK(fa.cx_px == Approx(fb.cx_px).epsilon(1e-13));
        CHECK(fa.cy_px == Approx(fb.cy_px).epsilon(1e-13));
        CHECK(fa.I1_px2 == Approx(fb.I1_px2).epsilon(1e-12));
        CHECK(fa.I2_px2 == Approx(fb.I2_px2).epsilon(1e-12));
        CHECK(fa.touches_border == fb.touches_border);
      }
    }
  }
}

TEST_CASE("Split: generated touching pairs are split, single fragments are not (seeds 1-8)",
          "[imaging][split]") {
  int pairs = 0, pairs_split = 0, singles = 0, over_split = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    SyntheticScanParams gp;
    gp.seed = seed;
    const SyntheticScan s = generate_scan(gp);
    ScanParams p;
    p.split_touching = true;
    const ScanResult r = analyze_image(s.image, 600, p);
    const ScanParams whole;
    // Count the pieces inside each true component: crisp-mask component at a piece pixel.
    std::vector<int> pieces(s.truth.size() + 1, 0);
    const auto truth_at = [&](int x, int y) -> int {
      double best = 1e300;
      int id = 0;
      for (const auto& t : s.truth) {
        const double d = std::hypot(t.cx_px - x, t.cy_px - y) / std::sqrt(double(t.area_px));
        if (d < best) {
          best = d;
          id = static_cast<int>(t.id);
        }
      }
      return id;
    };
    for (const Fragment& f : r.fragments)
      ++pieces[static_cast<std::size_t>(truth_at(int(f.cx_px), int(f.cy_px)))];
    std::int64_t area_split = 0, area_whole = 0;
    for (const Fragment& f : r.fragments) area_split += f.area_px;
    for (const Fragment& f : analyze_image(s.image, 600, whole).fragments) area_whole += f.area_px;
    CHECK(area_split == area_whole);  // splitting moves pixels between pieces, never loses them
    for (const auto& t : s.truth) {
      const int k = pieces[static_cast<std::size_t>(t.id)];
      if (t.n_parts == 2) {
        ++pairs;
        pairs_split += k == 2;
      } else {
        ++singles;
        over_split += k > 1;
      }
    }
  }
  INFO(pairs_split << " of " << pairs << " pairs split, " << over_split << " of " << singles
                   << " singles over-split");
  CHECK(pairs == 16);
  CHECK(pairs_split >= 12);
  CHECK(over_split <= 2);
}

TEST_CASE("Threshold: a 7000 x 5000 generated scan, every fragment found once, mass within 1 %",
          "[imaging][threshold][slow]") {
  SyntheticScanParams gp;
  gp.width_px = 7000;
  gp.height_px = 5000;
  gp.n_fragments = 4000;
  gp.n_touching_pairs = 20;
  gp.n_border = 20;
  gp.n_dust = 2000;
  gp.seed = 42;
  check_scan(gp);
}

TEST_CASE("Threshold: invert finds dark fragments on a light background exactly as light on dark",
          "[imaging][threshold]") {
  SyntheticScanParams gp;
  gp.seed = 9;
  const SyntheticScan s = generate_scan(gp);
  GreyImage negative = s.image;
  for (auto& v : negative.pixels) v = static_cast<std::uint16_t>(255 - v);
  ScanParams p;
  p.invert = true;
  const ScanResult a = analyze_image(s.image, 600, ScanParams{}),
                   b = analyze_image(negative, 600, p);
  REQUIRE(a.fragments.size() == b.fragments.size());
  for (std::size_t i = 0; i < a.fragments.size(); ++i) {
    CHECK(a.fragments[i].area_px == b.fragments[i].area_px);
    CHECK(a.fragments[i].sqrt_I1_I2 == b.fragments[i].sqrt_I1_I2);
  }
  CHECK(analyze_image(negative, 600, ScanParams{}).fragments.size() != a.fragments.size());
}
