// The virtual scanner: exact area and moments of unions of discs, exact pixel coverage, the
// resting pose, the page layout (no overlaps unless asked), the page files (TIFF read back
// here byte by byte) and the refusals of bad input.
#include <fmt/format.h>
#include <zlib.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <random>
#include <vector>

#include "fragkit/error.hpp"
#include "fragkit/sim/render/png_writer.hpp"
#include "fragkit/studies/disc_union.hpp"
#include "fragkit/studies/resting.hpp"
#include "fragkit/studies/virtual_scanner.hpp"

using namespace fragkit::studies;
namespace fs = std::filesystem;
using Catch::Contains;
using std::numbers::pi;

namespace {

fs::path scratch(const std::string& name) {
  const auto d = fs::path(FRAGKIT_TEST_TMP) / "virtual_scan" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A 16-bit grey TIFF as encode_tiff_grey writes it: width, height, samples.
struct Tiff {
  std::uint32_t w = 0, h = 0;
  double dpi = 0;
  std::vector<std::uint16_t> v;
};
Tiff read_tiff16(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> b((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
  REQUIRE(b.size() > 8);
  REQUIRE(b[0] == 'I');
  auto u16 = [&](std::size_t o) { return std::uint32_t(b[o]) | std::uint32_t(b[o + 1]) << 8; };
  auto u32 = [&](std::size_t o) { return u16(o) | u16(o + 2) << 16; };
  Tiff t;
  const std::size_t ifd = u32(4), n = u16(ifd);
  std::size_t offset = 0;
  double xres = 0;
  int unit = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t e = ifd + 2 + 12 * i;
    const auto tag = u16(e);
    if (tag == 256) t.w = u32(e + 8);
    if (tag == 257) t.h = u32(e + 8);
    if (tag == 258) REQUIRE(u16(e + 8) == 16);
    if (tag == 273) offset = u32(e + 8);
    if (tag == 282) xres = double(u32(u32(e + 8))) / double(u32(u32(e + 8) + 4));
    if (tag == 296) unit = int(u16(e + 8));
  }
  REQUIRE(unit == 2);  // inch
  REQUIRE(xres > 0);
  t.dpi = xres;
  t.v.resize(std::size_t(t.w) * t.h);
  for (std::size_t i = 0; i < t.v.size(); ++i)
    t.v[i] = static_cast<std::uint16_t>(u16(offset + 2 * i));
  return t;
}

Collection one(Fragment3D body, double mass = 1e-9) {
  Collection c;
  CollectedFragment f;
  f.run = "test";
  f.mass_kg = mass;
  f.n_particles = static_cast<std::int64_t>(body.centre.size());
  f.body = std::move(body);
  c.fragments.push_back(std::move(f));
  c.sample_names = {"test"};
  c.m0_kg = 1e-6;
  c.density_kg_m3 = 900;
  return c;
}

ScannerParams clean(double dpi) {
  ScannerParams p;
  p.dpi = dpi;
  p.page_width_m = 0.004, p.page_height_m = 0.004;
  p.format = PageFormat::tiff;
  p.bits = 16;
  return p;
}

// A random cluster of touching spheres (each new one touches a random earlier one), bonded.
Fragment3D cluster(std::mt19937_64& g, int n, double r) {
  std::uniform_real_distribution<double> U(-1, 1), S(0.9, 1.1);
  Fragment3D f;
  f.centre.push_back({0, 0, 0});
  f.radius.push_back(r * S(g));
  while (static_cast<int>(f.centre.size()) < n) {
    const std::size_t k = std::uniform_int_distribution<std::size_t>(0, f.centre.size() - 1)(g);
    double x, y, z, l;
    do x = U(g), y = U(g), z = U(g), l = std::sqrt(x * x + y * y + z * z);
    while (l > 1 || l < 0.1);
    const double rn = r * S(g), d = f.radius[k] + rn;
    f.centre.push_back(
        {f.centre[k][0] + d * x / l, f.centre[k][1] + d * y / l, f.centre[k][2] + d * z / l});
    f.radius.push_back(rn);
    f.bonds.push_back(
        {static_cast<std::int32_t>(k), static_cast<std::int32_t>(f.centre.size() - 1)});
  }
  for (double rr : f.radius) f.mass.push_back(rr * rr * rr);
  return f;
}

}  // namespace

TEST_CASE("disc union: exact area, moments and pixel coverage", "[scan]") {
  SECTION("one disc: pi r^2, second moments r^2 / 4, coverage sums to the area") {
    const std::vector<Disc> d{{10.3, 12.7, 5.2}};
    const auto m = union_moments(d);
    CHECK(m.area == Approx(pi * 5.2 * 5.2).epsilon(1e-13));
    CHECK(m.cx == Approx(10.3).epsilon(1e-13));
    CHECK(m.ixx == Approx(5.2 * 5.2 / 4).epsilon(1e-12));
    CHECK(m.iyy == Approx(5.2 * 5.2 / 4).epsilon(1e-12));
    CHECK(m.sqrt_i1_i2 == Approx(1).epsilon(1e-12));
    const auto cov = union_coverage(d, 0, 0, 20, 20);
    double s = 0;
    for (double v : cov) s += v;
    CHECK(s == Approx(m.area).epsilon(1e-12));
  }
  SECTION(
      "random overlapping discs: coverage against fine supersampling, sum against the exact area") {
    std::mt19937_64 g(3);
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<Disc> d;
    for (int i = 0; i < 60; ++i) d.push_back({12 + 16 * U(g), 12 + 16 * U(g), 1 + 3 * U(g)});
    d.push_back(d[5]);  // an identical copy changes nothing
    const auto m = union_moments(d);
    const auto cov = union_coverage(d, 5, 5, 30, 30);
    double s = 0;
    for (double v : cov) {
      REQUIRE(v >= 0);
      REQUIRE(v <= 1);
      s += v;
    }
    CHECK(s == Approx(m.area).epsilon(1e-11));
    // 400 x 400 sample points per pixel: the sampling error is ~ boundary length / 400
    double worst = 0;
    for (int j = 8; j < 14; ++j)
      for (int i = 8; i < 14; ++i) {
        const int K = 400;
        long in = 0;
        for (int a = 0; a < K; ++a)
          for (int b = 0; b < K; ++b) {
            const double x = 5 + i + (a + 0.5) / K, y = 5 + j + (b + 0.5) / K;
            for (const auto& c : d)
              if ((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y) < c.r * c.r) {
                ++in;
                break;
              }
          }
        worst = std::max(worst, std::abs(cov[std::size_t(j) * 30 + i] - double(in) / (K * K)));
      }
    CHECK(worst < 1e-4);
  }
  SECTION("a disc leaving the window is refused") {
    const std::vector<Disc> d{{1, 1, 2}};
    CHECK_THROWS_WITH(union_coverage(d, 0, 0, 10, 10), Contains("leaves the 10 x 10 window"));
  }
}

TEST_CASE("virtual scan: a single sphere has projected area pi r^2 to the pixel's error",
          "[scan]") {
  for (const double dpi : {300.0, 1200.0, 2400.0}) {
    for (const double r : {0.05e-3, 0.13e-3, 0.4e-3}) {
      Fragment3D f;
      f.centre = {{1e-3, -2e-3, 5e-3}};
      f.radius = {r};
      f.mass = {1};
      const auto dir = scratch(fmt::format("sphere_{}_{}", dpi, r * 1e6));
      const ScannerParams p = clean(dpi);
      const auto rep = virtual_scan(one(f), p, dir);
      REQUIRE(rep.rows.size() == 1);
      REQUIRE(rep.pages.size() == 1);
      const double px = 0.0254 / dpi, area_px = pi * r * r / (px * px);
      CHECK(rep.rows[0].area_m2 == Approx(pi * r * r).epsilon(1e-12));
      CHECK(rep.rows[0].area_px == Approx(area_px).epsilon(1e-12));
      CHECK(rep.rows[0].sqrt_I1_I2 == Approx(1).epsilon(1e-9));
      // the page: coverage from the 16-bit levels sums to pi r^2 (quantisation only), and the
      // pixels above half coverage count pi r^2 to within half a pixel along the outline
      const Tiff t = read_tiff16(rep.pages[0]);
      const double bg = std::round(p.background * 65535), fg = std::round(p.foreground * 65535);
      double sum = 0;
      long above = 0;
      for (auto v : t.v) {
        sum += (double(v) - bg) / (fg - bg);
        above += (double(v) - bg) / (fg - bg) > 0.5;
      }
      INFO("dpi " << dpi << ", r " << r << " m, area " << area_px << " px");
      CHECK(std::abs(sum - area_px) < 1e-3 + 1e-5 * area_px);
      CHECK(std::abs(double(above) - area_px) <= 0.5 * 2 * pi * std::sqrt(area_px / pi) + 1);
    }
  }
}

TEST_CASE("virtual scan: a dimer lying flat has its analytic sqrt(I1/I2)", "[scan]") {
  // two touching spheres, any direction in space: they lie with their axis on the glass
  const double r1 = 0.1e-3, r2 = 0.07e-3, d = r1 + r2;
  const double ux = 0.3, uy = -0.5, uz = 0.81, ul = std::sqrt(ux * ux + uy * uy + uz * uz);
  Fragment3D f;
  f.centre = {{0, 0, 0}, {d * ux / ul, d * uy / ul, d * uz / ul}};
  f.radius = {r1, r2};
  f.mass = {r1 * r1 * r1, r2 * r2 * r2};
  const auto pose = resting_pose(f);
  CHECK(pose.kind == RestKind::collinear);
  CHECK(std::abs(pose.normal[0] * ux + pose.normal[1] * uy + pose.normal[2] * uz) < 1e-12);
  // two discs touching at one point: areas A_i, centres 0 and d along the axis
  const double a1 = pi * r1 * r1, a2 = pi * r2 * r2, a = a1 + a2, xm = a2 * d / a;
  const double ixx = (a1 * (r1 * r1 / 4 + xm * xm) + a2 * (r2 * r2 / 4 + (d - xm) * (d - xm))) / a;
  const double iyy = (a1 * r1 * r1 / 4 + a2 * r2 * r2 / 4) / a;
  const double expected = std::sqrt(ixx / iyy);
  ScannerParams p = clean(2400);
  const auto rep = virtual_scan(one(f), p, scratch("dimer"));
  REQUIRE(rep.rows.size() == 1);
  CHECK(rep.rows[0].rest == RestKind::collinear);
  CHECK(rep.rows[0].area_m2 == Approx(a).epsilon(1e-12));
  CHECK(rep.rows[0].sqrt_I1_I2 == Approx(expected).epsilon(1e-9));
  // the rendered page's coverage-weighted moments (unit-square pixels) agree to 0.5 %
  const Tiff t = read_tiff16(rep.pages[0]);
  const double bg = std::round(p.background * 65535), fg = std::round(p.foreground * 65535);
  double s = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (std::uint32_t y = 0; y < t.h; ++y)
    for (std::uint32_t x = 0; x < t.w; ++x) {
      const double w = (double(t.v[std::size_t(y) * t.w + x]) - bg) / (fg - bg);
      s += w, sx += w * x, sy += w * y, sxx += w * x * x, syy += w * y * y, sxy += w * x * y;
    }
  const double mx = sx / s, my = sy / s, cxx = sxx / s - mx * mx + 1.0 / 12,
               cyy = syy / s - my * my + 1.0 / 12, cxy = sxy / s - mx * my;
  const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy, q = std::sqrt(tr * tr / 4 - det);
  CHECK(std::sqrt((tr / 2 + q) / (tr / 2 - q)) == Approx(expected).epsilon(5e-3));
  CHECK(rep.rows[0].x_px == Approx(mx).margin(0.02));
  CHECK(rep.rows[0].y_px == Approx(my).margin(0.02));
}

TEST_CASE("resting pose: a box of spheres lies on its largest face", "[scan]") {
  Fragment3D f;
  for (double x : {0.0, 1.0})
    for (double y : {0.0, 2.0})
      for (double z : {0.0, 3.0}) f.centre.push_back({x * 1e-4, y * 1e-4, z * 1e-4});
  f.radius.assign(8, 0.4e-4);
  f.mass.assign(8, 1);
  const auto pose = resting_pose(f);
  CHECK(pose.kind == RestKind::hull_face);
  CHECK(std::abs(pose.normal[0]) == Approx(1).epsilon(1e-12));
  CHECK(pose.com_height == Approx(0.5e-4).epsilon(1e-9));
  // three particles lie flat on their plane
  Fragment3D t;
  t.centre = {{0, 0, 0}, {1e-4, 0, 1e-4}, {0, 1e-4, 0}};
  t.radius.assign(3, 0.5e-4);
  const auto pt = resting_pose(t);
  CHECK(pt.kind == RestKind::planar);
  const double n = std::sqrt(1.0 / 2);
  CHECK(std::abs(pt.normal[0] * -n + pt.normal[2] * n) == Approx(1).epsilon(1e-9));
}

TEST_CASE("virtual scan: fragments never overlap on the pages unless asked to touch", "[scan]") {
  std::mt19937_64 g(11);
  Collection c;
  for (int k = 0; k < 150; ++k) {
    CollectedFragment f;
    f.run = "clusters";
    f.fragment = k;
    f.body = cluster(
        g, 1 + static_cast<int>(std::pow(40.0, std::uniform_real_distribution<double>(0, 1)(g))),
        0.12e-3);
    f.n_particles = static_cast<std::int64_t>(f.body.centre.size());
    f.mass_kg = 900 * 4.0 / 3.0 * pi * 0.12e-3 * 0.12e-3 * 0.12e-3 * double(f.n_particles);
    c.fragments.push_back(std::move(f));
  }
  c.sample_names = {"clusters"};
  c.m0_kg = 1e-5;
  c.density_kg_m3 = 900;
  for (const double touching : {0.0, 0.4}) {
    ScannerParams p;
    p.dpi = 600;
    p.page_width_m = 0.012, p.page_height_m = 0.012;  // small pages: several of them
    p.touching = touching;
    p.seed = 4;
    const auto rep = virtual_scan(c, p, scratch(fmt::format("layout_{}", touching)));
    REQUIRE(rep.rows.size() == c.fragments.size());
    CHECK(rep.pages.size() > 1);
    CHECK(rep.touching_pairs == std::llround(touching * 150 / 2));
    const int gap = static_cast<int>(std::ceil(p.gap()));
    long touching_rows = 0;
    for (const auto& a : rep.rows) {
      CHECK(a.bbox_x >= gap);
      CHECK(a.bbox_y >= gap);
      CHECK(a.bbox_x + a.bbox_w <= rep.width_px - gap);
      CHECK(a.bbox_y + a.bbox_h <= rep.height_px - gap);
      if (a.touching >= 0) {
        ++touching_rows;
        CHECK(rep.rows[static_cast<std::size_t>(a.touching)].touching == a.id);
      }
      for (const auto& b : rep.rows) {
        if (b.id <= a.id || b.page != a.page || a.touching == b.id) continue;
        const bool apart =
            a.bbox_x + a.bbox_w + gap <= b.bbox_x || b.bbox_x + b.bbox_w + gap <= a.bbox_x ||
            a.bbox_y + a.bbox_h + gap <= b.bbox_y || b.bbox_y + b.bbox_h + gap <= a.bbox_y;
        INFO("fragments " << a.id << " and " << b.id << " on page " << a.page);
        CHECK(apart);
      }
    }
    CHECK(touching_rows == 2 * rep.touching_pairs);
  }
}

TEST_CASE("virtual scan: fragments below one pixel are powder, counted with their mass", "[scan]") {
  Fragment3D big, dust;
  big.centre = {{0, 0, 0}};
  big.radius = {0.2e-3};
  dust.centre = {{0, 0, 0}};
  dust.radius = {0.004e-3};  // pi r^2 = 0.16 px^2 at 1200 dpi
  Collection c = one(big, 3e-8);
  c.fragments.push_back(c.fragments[0]);
  c.fragments[1].body = dust;
  c.fragments[1].mass_kg = 1e-8;
  const auto rep = virtual_scan(c, clean(1200), scratch("powder"));
  CHECK(rep.rows.size() == 1);
  CHECK(rep.powder_fragments == 1);
  CHECK(rep.powder_mass_kg == Approx(1e-8));
  CHECK(rep.total_mass_kg == Approx(4e-8));
}

TEST_CASE("virtual scan: bad input is refused naming the option or file", "[scan]") {
  Fragment3D f;
  f.centre = {{0, 0, 0}};
  f.radius = {0.1e-3};
  ScannerParams p = clean(0);
  CHECK_THROWS_WITH(virtual_scan(one(f), p, scratch("bad")), Contains("--dpi"));
  p = clean(600);
  p.touching = 1.5;
  CHECK_THROWS_WITH(virtual_scan(one(f), p, scratch("bad")), Contains("--touching"));
  p = clean(600);
  p.bits = 12;
  CHECK_THROWS_WITH(p.validate(), Contains("--bits"));
  f.radius = {3e-3};  // 6 mm across: larger than the 4 mm page
  CHECK_THROWS_WITH(virtual_scan(one(f), clean(600), scratch("bad")), Contains("larger than the"));
  CHECK_THROWS_WITH(collect_fragments({scratch("bad") / "missing.h5"}), Contains("missing.h5"));
}

TEST_CASE("virtual scan: pages carry their resolution (PNG pHYs, TIFF XResolution)", "[scan]") {
  const std::vector<std::uint16_t> v{0, 1000, 65535, 7, 300, 42};
  const auto png = fragkit::sim::encode_png_grey(3, 2, 16, v, 600);
  // IHDR: 16 bits, colour type 0 (grey); pHYs: 23622 px/m = 600 dpi, unit metre
  REQUIRE(png.size() > 33);
  CHECK(png[24] == 16);
  CHECK(png[25] == 0);
  auto be32 = [&](std::size_t o) {
    return std::uint32_t(png[o]) << 24 | std::uint32_t(png[o + 1]) << 16 |
           std::uint32_t(png[o + 2]) << 8 | png[o + 3];
  };
  std::size_t o = 8, idat = 0, idat_len = 0;
  bool phys = false;
  while (o + 8 <= png.size()) {
    const std::uint32_t len = be32(o);
    const std::string type(png.begin() + static_cast<std::ptrdiff_t>(o + 4),
                           png.begin() + static_cast<std::ptrdiff_t>(o + 8));
    if (type == "pHYs") {
      phys = true;
      CHECK(be32(o + 8) == 23622);
      CHECK(be32(o + 12) == 23622);
      CHECK(png[o + 16] == 1);
    }
    if (type == "IDAT") idat = o + 8, idat_len = len;
    o += 12 + len;
  }
  CHECK(phys);
  REQUIRE(idat > 0);
  std::vector<std::uint8_t> raw(2 * (1 + 3 * 2));
  uLongf raw_len = raw.size();
  REQUIRE(uncompress(raw.data(), &raw_len, png.data() + idat, idat_len) == Z_OK);
  REQUIRE(raw_len == raw.size());
  for (int y = 0; y < 2; ++y) {
    CHECK(raw[std::size_t(y) * 7] == 0);  // filter none
    for (int x = 0; x < 3; ++x) {
      const std::size_t at = std::size_t(y) * 7 + 1 + 2 * std::size_t(x);
      CHECK((std::uint32_t(raw[at]) << 8 | raw[at + 1]) ==
            v[std::size_t(y) * 3 + x]);  // big-endian
    }
  }
  const auto dir = scratch("tiff");
  const auto tif = encode_tiff_grey(3, 2, 16, v, 1200);
  {
    std::ofstream os(dir / "t.tif", std::ios::binary);
    os.write(reinterpret_cast<const char*>(tif.data()), static_cast<std::streamsize>(tif.size()));
  }
  const Tiff t = read_tiff16(dir / "t.tif");
  CHECK(t.w == 3);
  CHECK(t.h == 2);
  CHECK(t.v == v);
  CHECK(t.dpi == 1200);
  CHECK_THROWS_WITH(fragkit::sim::encode_png_grey(3, 2, 12, v, 600), Contains("8 or 16"));
}
