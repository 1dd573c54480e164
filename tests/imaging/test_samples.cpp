// Regression: the shipped sample scans against their ground truth files.
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>

#include "fragkit/imaging/scan_analysis.hpp"
#include "test_support.hpp"

using namespace fragkit::imaging;
using namespace fragkit::imaging::test;

namespace {
struct Truth {
  long area;
  double cx, cy, shape;
  int border;
};
std::vector<Truth> read_truth(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::vector<Truth> out;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("id,", 0) == 0) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    long id;
    Truth t{};
    int parts;
    s >> id >> t.area >> t.cx >> t.cy >> t.shape >> t.border >> parts;
    out.push_back(t);
  }
  return out;
}
}  // namespace

TEST_CASE("Samples: data-samples/scans match their ground truth (found once, mass within 1 %)",
          "[imaging][samples]") {
  const std::filesystem::path dir = std::filesystem::path(FRAGKIT_DATA_DIR) / "scans";
  for (const char* stem : {"scan_a.png", "scan_b.tif", "scan_c.jpg"}) {
    const auto truth =
        read_truth(dir / (std::filesystem::path(stem).stem().string() + "_truth.csv"));
    const ScanResult r = analyze_file(dir / stem, ScanParams{});
    INFO(stem);
    REQUIRE(!truth.empty());
    CHECK(r.fragments.size() == truth.size());
    std::vector<int> hits(r.fragments.size(), 0);
    double w_true = 0, w_found = 0;
    for (const Truth& t : truth) {
      std::size_t best = 0;
      double bd = 1e300;
      for (std::size_t i = 0; i < r.fragments.size(); ++i) {
        const double d = std::hypot(r.fragments[i].cx_px - t.cx, r.fragments[i].cy_px - t.cy);
        if (d < bd) {
          bd = d;
          best = i;
        }
      }
      CHECK(bd <= 1.0 + 0.1 * std::sqrt(double(t.area)));
      ++hits[best];
      w_true += std::pow(double(t.area), 1.5);
      w_found += std::pow(double(r.fragments[best].area_px), 1.5);
      CHECK(r.fragments[best].touches_border == (t.border == 1));
      if (t.area >= 1000) CHECK(std::abs(r.fragments[best].area_px - t.area) <= 0.01 * t.area);
    }
    for (int h : hits) CHECK(h == 1);
    CHECK(w_found == Approx(w_true).epsilon(0.01));
  }
}
