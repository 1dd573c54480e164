// Batches -> fragment table: mass calibration, sample ids, empty scans, errors.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "fragkit/error.hpp"
#include "fragkit/fragment_table.hpp"
#include "fragkit/imaging/batch.hpp"
#include "fragkit/imaging/image_io.hpp"
#include "fragkit/imaging/synthetic_scan.hpp"
#include "test_support.hpp"

using namespace fragkit::imaging;
using namespace fragkit::imaging::test;
using Catch::Contains;

namespace {
std::filesystem::path make_scan(const std::string& name, std::uint64_t seed, int n_fragments) {
  SyntheticScanParams gp;
  gp.width_px = 200;
  gp.height_px = 150;
  gp.seed = seed;
  gp.n_fragments = n_fragments;
  gp.max_radius_px = 20;
  gp.n_touching_pairs = 0;
  gp.n_border = n_fragments > 0 ? 1 : 0;
  gp.n_dust = n_fragments > 0 ? 20 : 0;
  const auto path = tmp_dir() / name;
  write_png(generate_scan(gp).image, path, 600);
  return path;
}
}  // namespace

TEST_CASE("Batch: calibration to the weighed sample mass, sample ids per scan, empty scan kept",
          "[imaging][batch]") {
  const std::vector<std::filesystem::path> paths{
      make_scan("b1.png", 1, 10), make_scan("b_empty.png", 2, 0), make_scan("b3.png", 3, 12)};
  std::size_t calls = 0;
  const auto results = analyze_batch(paths, ScanParams{}, 2, tmp_dir() / "overlays",
                                     [&](std::size_t, std::size_t total, const ScanResult&) {
                                       ++calls;
                                       CHECK(total == 3);
                                     });
  CHECK(calls == 3);
  REQUIRE(results.size() == 3);
  CHECK(results[1].fragments.empty());
  CHECK(std::filesystem::exists(tmp_dir() / "overlays" / "b3_overlay.png"));
  MassCalibration cal;
  cal.sample_mass_kg = 2.5e-3;
  BatchSummary sum;
  const auto t = build_table(results, cal, "test", &sum);
  CHECK(t.size() == results[0].fragments.size() + results[2].fragments.size());
  CHECK(t.sample_names == std::vector<std::string>{"b1", "b_empty", "b3"});
  CHECK(t.sample.front() == 0);
  CHECK(t.sample.back() == 2);
  double total = 0;
  for (double m : t.mass) total += m;
  CHECK(total == Approx(2.5e-3).epsilon(1e-12));
  CHECK(t.m0 == 2.5e-3);
  CHECK(t.source == fragkit::Source::experiment);
  // m ~ w^(3/2): mass ratios equal area ratios to the power 3/2 (paper).
  CHECK(t.mass[1] / t.mass[0] ==
        Approx(std::pow(double(t.area_px[1]) / double(t.area_px[0]), 1.5)).epsilon(1e-12));
  CHECK(t.detection_limit ==
        Approx(sum.k_si * std::pow(5 * std::pow(0.0254 / 600, 2), 1.5)).epsilon(1e-12));
  CHECK(sum.recovered_mass_fraction < 0);  // undefined: calibrated to the weighed mass
  CHECK(sum.scans[1].n_fragments == 0);
  CHECK(sum.report().find("b_empty") != std::string::npos);
  write_summary_csv(sum, tmp_dir() / "summary.csv");
  const auto bytes = read_file(tmp_dir() / "summary.csv");
  const std::string text(bytes.begin(), bytes.end());
  CHECK(text.find("scan,sample,dpi,n_fragments,n_border,n_specks,threshold_mode,threshold") !=
        std::string::npos);
  CHECK(text.find("\nb_empty,1,600,0,0,") != std::string::npos);
  CHECK(text.find("# n_fragments: " + std::to_string(t.size())) != std::string::npos);
}

TEST_CASE("Batch: without a calibration mass_rel is w^(3/2) over the batch, mass NaN, round trips",
          "[imaging][batch]") {
  const auto results =
      analyze_batch({make_scan("u1.png", 7, 10), make_scan("u2.png", 8, 12)}, ScanParams{}, 2);
  const auto t = build_table(results, MassCalibration{}, "test");
  REQUIRE(t.size() > 10);
  CHECK_FALSE(t.calibrated());
  CHECK(std::isnan(t.m0));
  double total = 0, w32 = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    CHECK(std::isnan(t.mass[i]));
    total += t.mass_rel[i];
    w32 += std::pow(double(t.area_px[i]), 1.5);
  }
  CHECK(total == Approx(1).epsilon(1e-12));
  CHECK(t.mass_rel[0] ==
        Approx(std::pow(double(t.area_px[0]), 1.5) / w32).epsilon(1e-12));  // same dpi
  // the detection limit is relative too: a 5 px fragment
  CHECK(t.detection_limit_rel() == Approx(std::pow(5.0, 1.5) / w32).epsilon(1e-12));
  for (const char* name : {"uncal.h5", "uncal.csv"}) {
    const auto path = tmp_dir() / name;
    if (path.extension() == ".h5")
      fragkit::write_table_hdf5(t, path);
    else
      fragkit::write_table_csv(t, path);
    const auto back = fragkit::read_table(path);
    INFO(name);
    CHECK_FALSE(back.calibrated());
    REQUIRE(back.size() == t.size());
    CHECK(back.mass_rel == t.mass_rel);
    CHECK(std::isnan(back.mass[0]));
    CHECK(back.detection_limit_rel() == t.detection_limit_rel());
  }
  auto other = t;
  CHECK_THROWS_WITH(other.append(t), Contains("not calibrated"));
}

TEST_CASE("Batch: density and shape factor give absolute masses and the recovered fraction",
          "[imaging][batch]") {
  // One disc of known pixel count at 600 dpi: m = F rho A^(3/2).
  const auto disc = [](int x, int y) {
    return (x - 30) * (x - 30) + (y - 30) * (y - 30) <= 20 * 20;
  };
  const Direct d = direct_moments(60, 60, disc);
  ScanResult r = analyze_image(binary_image(60, 60, disc), 600, exact_params());
  r.name = "disc";
  MassCalibration cal;
  cal.density_kg_m3 = 900;                                   // polypropylene
  cal.shape_factor = 4 / (3 * std::sqrt(std::numbers::pi));  // sphere
  const double area = d.n * std::pow(0.0254 / 600, 2);
  const double mass = cal.shape_factor * cal.density_kg_m3 * std::pow(area, 1.5);
  cal.sample_mass_kg = mass / 0.99;  // 99 % recovered
  BatchSummary sum;
  const auto t = build_table({r}, cal, "test", &sum);
  REQUIRE(t.size() == 1);
  CHECK(t.area_m2[0] == Approx(area).epsilon(1e-12));
  CHECK(t.mass[0] == Approx(mass).epsilon(1e-12));
  CHECK(sum.recovered_mass_fraction == Approx(0.99).epsilon(1e-12));
  // A sphere of radius R seen from above: F rho (pi R^2)^(3/2) = rho 4/3 pi R^3.
  const double R = std::sqrt(area / std::numbers::pi);
  CHECK(t.mass[0] == Approx(900 * 4.0 / 3 * std::numbers::pi * R * R * R).epsilon(1e-12));
}

TEST_CASE("Batch: the table round-trips through HDF5 and CSV with the imaging columns",
          "[imaging][batch]") {
  const auto results = analyze_batch({make_scan("rt.png", 4, 8)}, ScanParams{}, 1);
  MassCalibration cal;
  cal.sample_mass_kg = 1e-3;
  const auto t = build_table(results, cal, "fragscan rt.png");
  fragkit::write_table_hdf5(t, tmp_dir() / "rt.h5");
  fragkit::write_table_csv(t, tmp_dir() / "rt.csv");
  for (const char* f : {"rt.h5", "rt.csv"}) {
    const auto back = fragkit::read_table(tmp_dir() / f);
    INFO(f);
    CHECK(back.size() == t.size());
    CHECK(back.area_px == t.area_px);
    CHECK(back.touches_border == t.touches_border);
    CHECK(back.mass_rel.at(0) == Approx(t.mass_rel.at(0)).epsilon(1e-12));
  }
  const auto lines = read_file(tmp_dir() / "rt.csv");
  const std::string text(lines.begin(), lines.end());
  CHECK(text.find("image,label,area_px,area_m2,cx,cy,sqrt_I1_I2,touches_border,mass,mass_rel") !=
        std::string::npos);
}

TEST_CASE("Batch: shape check bins sqrt(I1/I2) by mass", "[imaging][batch]") {
  fragkit::FragmentTable t;
  t.mass = {1, 2, 100, 200};
  t.mass_rel = {0.001, 0.002, 0.1, 0.2};
  t.sample = {0, 0, 0, 0};
  t.sqrt_I1_I2 = {1.5, 2.5, 1.8, 2.0};
  const auto bins = shape_check(t, 1);
  REQUIRE(bins.size() == 2);
  CHECK(bins[0].count == 2);
  CHECK(bins[0].mean == Approx(2.0));
  CHECK(bins[0].sd == Approx(std::sqrt(0.5)));
  CHECK(bins[1].mean == Approx(1.9));
  CHECK(bins[0].mass_rel_lo == Approx(0.001));
}

TEST_CASE("Batch: no fragments anywhere, bad calibration and bad files are errors with names",
          "[imaging][batch][errors]") {
  const auto e1 = make_scan("e1.png", 5, 0), e2 = make_scan("e2.png", 6, 0);
  const auto results = analyze_batch({e1, e2}, ScanParams{}, 2);
  MassCalibration cal;
  cal.sample_mass_kg = 1;
  CHECK_THROWS_WITH(build_table(results, cal, ""),
                    Contains("no fragments") && Contains("e1.png") && Contains("e2.png"));
  MassCalibration none;
  CHECK_NOTHROW(none.validate());  // not calibrated: relative masses
  none.m0_kg = 1;
  CHECK_THROWS_WITH(none.validate(),
                    Contains("MassCalibration::m0_kg = 1") && Contains("needs a mass calibration"));
  MassCalibration half;
  half.density_kg_m3 = 900;
  CHECK_THROWS_WITH(half.validate(), Contains("MassCalibration::shape_factor = 0"));
  CHECK_THROWS_WITH(analyze_batch({e1, tmp_dir() / "missing.png"}, ScanParams{}, 2),
                    Contains("missing.png"));
  CHECK_THROWS_WITH(analyze_batch({e1}, ScanParams{}, 0), Contains("threads = 0"));
}
