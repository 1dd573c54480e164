// Scan files: depth, resolution tags, and every bad-input path with its message.
#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fragkit/error.hpp"
#include "fragkit/imaging/image_io.hpp"
#include "fragkit/imaging/scan_analysis.hpp"
#include "fragkit/imaging/synthetic_scan.hpp"
#include "fragkit/memory.hpp"
#include "test_support.hpp"

using namespace fragkit::imaging;
using namespace fragkit::imaging::test;
using Catch::Contains;

namespace {
GreyImage small_scan(int bits) {
  SyntheticScanParams gp;
  gp.width_px = 160;
  gp.height_px = 120;
  gp.n_fragments = 8;
  gp.max_radius_px = 15;
  gp.n_touching_pairs = 0;
  gp.bit_depth = bits;
  return generate_scan(gp).image;
}
}  // namespace

TEST_CASE("IO: 16-bit TIFF and PNG are read without losing depth", "[imaging][io]") {
  const GreyImage img = small_scan(16);
  for (const char* name : {"deep.tif", "deep.png"}) {
    const auto path = tmp_dir() / name;
    if (std::string(name).ends_with(".tif"))
      write_tiff(img, path, 1200);
    else
      write_png(img, path, 1200);
    std::optional<ResolutionTag> tag;
    const GreyImage back = read_grey_image(path, &tag);
    INFO(name);
    CHECK(back.bit_depth == 16);
    CHECK(back.pixels == img.pixels);  // lossless, all 16 bits
    REQUIRE(tag);
    CHECK(tag->dpi == 1200);
  }
}

TEST_CASE("IO: resolution from PNG pHYs, TIFF tag and JPEG JFIF, --dpi overrides",
          "[imaging][io]") {
  const GreyImage img = small_scan(8);
  write_png(img, tmp_dir() / "r.png", 600);
  write_tiff(img, tmp_dir() / "r.tif", 2400, false);
  write_jpeg(img, tmp_dir() / "r.jpg", 300);
  const ScanResult png = analyze_file(tmp_dir() / "r.png", ScanParams{});
  CHECK(png.dpi == 600);
  CHECK(png.dpi_source == "PNG pHYs");
  CHECK(png.pixel_size_m == Approx(42.333e-6).epsilon(1e-4));
  const ScanResult tif = analyze_file(tmp_dir() / "r.tif", ScanParams{});
  CHECK(tif.dpi == 2400);
  CHECK(tif.dpi_source == "TIFF tag");
  const ScanResult jpg = analyze_file(tmp_dir() / "r.jpg", ScanParams{});
  CHECK(jpg.dpi == 300);
  CHECK(jpg.dpi_source == "JPEG JFIF");
  CHECK(jpg.fragments.size() == png.fragments.size());
  ScanParams p;
  p.dpi = 1000;
  CHECK(analyze_file(tmp_dir() / "r.png", p).dpi == 1000);
  CHECK(analyze_file(tmp_dir() / "r.png", p).dpi_source == "--dpi");
  CHECK(png.name == "r");
}

TEST_CASE("IO: colour PNG (8-bit) and TIFF (16-bit) are converted to grey with depth kept",
          "[imaging][io]") {
  for (int bits : {8, 16}) {
    const GreyImage img = small_scan(bits);
    cv::Mat grey(img.height, img.width, CV_16UC1, const_cast<std::uint16_t*>(img.pixels.data())), g,
        bgr;
    grey.convertTo(g, bits == 16 ? CV_16U : CV_8U);
    cv::cvtColor(g, bgr, cv::COLOR_GRAY2BGR);
    const auto path = tmp_dir() / (bits == 16 ? "colour16.tif" : "colour8.png");
    REQUIRE(cv::imwrite(path.string(), bgr));
    std::optional<ResolutionTag> tag;
    const GreyImage back = read_grey_image(path, &tag);
    INFO(bits << "-bit");
    CHECK(back.bit_depth == bits);
    CHECK(back.pixels == img.pixels);  // equal channels: luminance = grey, exactly
    ScanParams p;
    p.dpi = 600;
    CHECK(analyze_file(path, p).fragments.size() ==
          analyze_image(img, 600, ScanParams{}).fragments.size());
  }
}

TEST_CASE("IO: a scan without resolution tag and without --dpi is refused, naming the file",
          "[imaging][io][errors]") {
  write_png(small_scan(8), tmp_dir() / "notag.png", 0);
  CHECK_THROWS_WITH(analyze_file(tmp_dir() / "notag.png", ScanParams{}),
                    Contains("notag.png") && Contains("no resolution tag") && Contains("--dpi"));
}

TEST_CASE("IO: missing file, directory, empty, unknown, truncated and huge files are refused",
          "[imaging][io][errors]") {
  ScanParams p;
  p.dpi = 600;
  CHECK_THROWS_WITH(analyze_file(tmp_dir() / "nope.png", p),
                    Contains("nope.png") && Contains("does not exist"));
  CHECK_THROWS_WITH(analyze_file(tmp_dir(), p), Contains("it is a directory"));
  write_file(tmp_dir() / "empty.png", {});
  CHECK_THROWS_WITH(analyze_file(tmp_dir() / "empty.png", p),
                    Contains("empty.png") && Contains("empty file"));
  write_file(tmp_dir() / "text.png", {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'});
  CHECK_THROWS_WITH(analyze_file(tmp_dir() / "text.png", p),
                    Contains("unrecognised file signature"));

  const GreyImage img = small_scan(8);
  write_png(img, tmp_dir() / "full.png", 600);
  write_jpeg(img, tmp_dir() / "full.jpg", 600);
  write_tiff(img, tmp_dir() / "full.tif", 600, false);
  for (const char* ext : {"png", "jpg", "tif"}) {
    std::vector<std::uint8_t> b = read_file(tmp_dir() / (std::string("full.") + ext));
    b.resize(b.size() / 2);
    const auto cut = tmp_dir() / (std::string("cut.") + ext);
    write_file(cut, b);
    INFO(ext);
    CHECK_THROWS_WITH(analyze_file(cut, p),
                      Contains("cut.") && (Contains("truncated") || Contains("cannot be decoded")));
  }
  // A PNG whose header claims 100000 x 100000 pixels is refused before any allocation.
  std::vector<std::uint8_t> b = read_file(tmp_dir() / "full.png");
  for (int i : {16, 20}) {
    b[i] = 0;
    b[i + 1] = 0x01;
    b[i + 2] = 0x86;
    b[i + 3] = 0xA0;  // 100000, big-endian
  }
  write_file(tmp_dir() / "huge.png", b);
  CHECK_THROWS_WITH(analyze_file(tmp_dir() / "huge.png", p),
                    Contains("100000 x 100000") && Contains("max_pixels"));
  // With the pixel limit lifted, the memory it would take is refused (160 GB > this machine).
  p.max_pixels = 1ull << 40;
  if (fragkit::available_memory_bytes() > 0 && fragkit::available_memory_bytes() < 16e10)
    CHECK_THROWS_WITH(analyze_file(tmp_dir() / "huge.png", p),
                      Contains("huge.png") &&
                          Contains("decoding and analysing its 100000 x 100000 pixels needs about "
                                   "160 GB, more than the") &&
                          Contains("of memory available"));
}
