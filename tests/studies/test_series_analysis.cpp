#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "fragkit/error.hpp"
#include "fragkit/fit/pipeline.hpp"
#include "fragkit/studies/series_analysis.hpp"
#include "fragkit/studies/sweep_file.hpp"
#include "series_fake.hpp"

using namespace fragkit::sim;
namespace fs = std::filesystem;

namespace {

// The fake sweep: v0 = 40, 50, 60 with packing seeds 1, 2 (see series_fake.hpp).
fs::path fake_sweep(const std::string& name) {
  fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "series" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  SweepParams p;
  p.velocities = {40, 50, 60};
  p.realizations = 2;
  p.jobs = 1;
  series_fake::Counters c;
  auto r =
      run_sweep(Scene{}, "S", p, series_fake::impact_function(c), series_fake::packing_function(c));
  write_sweep_file(dir / "sweep.h5", r, p, "S", 20);
  return dir;
}

const HistogramBin& bin(const std::vector<HistogramBin>& h, double v, std::size_t k,
                        std::size_t bins) {
  std::size_t first = 0;
  while (h.at(first).velocity != v) first += bins;
  return h.at(first + k);
}

std::string read(const fs::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("Analysis: P(Phi) per velocity from known fragment angles", "[sim][series]") {
  const auto f = read_sweep_file(fake_sweep("phi") / "sweep.h5");
  AnalysisParams p;  // 18 bins of 10 degrees
  auto h = phi_distribution(f, p);
  REQUIRE(h.size() == 3 * 18);
  // v0 = 40: per impact largest (Phi 0, bin 0) and second (Phi 180, last bin); singles at
  // 5, 15, ... degrees: 9 (seed 1: 100-80-11) and 10 (seed 2) of them -> bins 0..8 twice, bin 9
  // once.
  const double total = 2 * 2 + 19;
  CHECK(bin(h, 40, 0, 18).count == 4);
  CHECK(bin(h, 40, 0, 18).value == Approx(4 / (total * 10)));
  CHECK(bin(h, 40, 9, 18).count == 1);
  CHECK(bin(h, 40, 10, 18).count == 0);
  CHECK(bin(h, 40, 17, 18).count == 2);
  CHECK(bin(h, 40, 17, 18).lo == 170);
  double integral = 0;
  for (std::size_t k = 0; k < 18; ++k) integral += bin(h, 50, k, 18).value * 10;
  CHECK(integral == Approx(1.0));

  p.min_particles = 2;  // only the two large pieces: half at 0, half at 180 degrees
  h = phi_distribution(f, p);
  CHECK(bin(h, 60, 0, 18).value == Approx(0.05));
  CHECK(bin(h, 60, 17, 18).value == Approx(0.05));
  CHECK(bin(h, 60, 5, 18).count == 0);
}

TEST_CASE("Analysis: F(m) per velocity from known fragment masses", "[sim][series]") {
  const auto f = read_sweep_file(fake_sweep("mass") / "sweep.h5");
  AnalysisParams p;  // 5 bins per decade, from one particle (m/M0 = 0.01) to 1: 10 bins
  auto h = mass_distribution(f, p);
  REQUIRE(h.size() == 3 * 10);
  const auto& b0 = bin(h, 40, 0, 10);
  CHECK(b0.lo == Approx(0.01));
  CHECK(b0.hi == Approx(std::pow(10.0, -1.8)));
  CHECK(b0.count == 19);  // the single particles of both realizations
  CHECK(b0.value == Approx(19 / (2 * (b0.hi - b0.lo))));
  // M = 0.8 lies in [10^-0.2, 1): the last bin; M_2nd = 0.10, 0.11 in [10^-1, 10^-0.8)
  CHECK(bin(h, 40, 9, 10).count == 2);
  CHECK(bin(h, 40, 5, 10).count == 2);
  std::int64_t n = 0;
  for (std::size_t k = 0; k < 10; ++k) n += bin(h, 50, k, 10).count;
  CHECK(n == 2 * 2 + 20 + 19);
}

TEST_CASE("Analysis: analyze writes the tables with the known aggregates, and plots",
          "[sim][series]") {
  const auto dir = fake_sweep("analyze");
  AnalysisParams p;
  p.bootstrap = 20;
  p.plots = true;
  auto rep = analyze_sweep(dir / "sweep.h5", dir / "out", p);
  CHECK(rep.aggregates.critical.v_c == Approx(50).epsilon(1e-12));
  CHECK(rep.warnings.empty());  // every fake impact stopped quietly
  const auto largest = read(dir / "out" / "largest_fragments.csv");
  CHECK_THAT(largest, Catch::Contains(
                          "v0,v0_over_vc,realizations,m_max_mean,m_max_err,m_2nd_mean,m_2nd_err\n"
                          "40,0.8,2,0.8,"));
  CHECK_THAT(largest, Catch::Contains("\n50,1,2,0.5,"));
  CHECK_THAT(read(dir / "out" / "critical_velocity.csv"), Catch::Contains("\n50,"));
  const auto impacts = read(dir / "out" / "impacts.csv");
  CHECK_THAT(impacts, Catch::Contains("\nv050_r01,50,1,2,1052,"));
  CHECK_THAT(read(dir / "out" / "phi_distribution.csv"), Catch::Contains("\n40,0,10,5,4,"));
  for (const char* name :
       {"largest_fragments", "largest_fragments_scaled", "phi_distribution", "mass_distribution"})
    for (const char* ext : {".png", ".svg"}) {
      INFO(name << ext);
      REQUIRE(fs::exists(dir / "out" / (std::string(name) + ext)));
      CHECK(fs::file_size(dir / "out" / (std::string(name) + ext)) > 1000);
    }
  CHECK(fs::exists(dir / "out" / "plots.gp"));
  // the xmin-stability plot of each fitted dataset (rung k = 1 of the fake's fragments is fitted)
  CHECK(fs::exists(dir / "out" / "xmin_stability_at_and_above_vc.gp"));
  CHECK(fs::file_size(dir / "out" / "xmin_stability_at_and_above_vc.png") > 1000);
  for (const auto& e : fs::directory_iterator(dir / "out"))
    CHECK_THAT(e.path().filename().string(), !Catch::Contains(".tmp"));  // no temporaries left
}

TEST_CASE("Analysis: invalid options name the field and the rule", "[sim][series]") {
  AnalysisParams p;
  p.phi_bins = 0;
  CHECK_THROWS_WITH(
      p.validate(),
      Catch::Contains("AnalysisParams::phi_bins = 0. Violated constraint: 1 <= phi_bins"));
  p = {};
  p.mass_bins_per_decade = 1000;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("mass_bins_per_decade = 1000"));
  p = {};
  p.min_particles = 0;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("min_particles >= 1"));
  p = {};
  p.bootstrap = -1;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("bootstrap >= 0"));
}

TEST_CASE("Analysis: F(m) fits through the fit pipeline recover a known exponent",
          "[sim][series]") {
  // Each impact: 1500 fragments with masses drawn from a pure power law, tau = 1.6, m >= 1e-9 kg.
  constexpr double kTau = 1.6, kMin = 1e-9;
  ImpactFunction power_law = [](const Scene& s, const Packing&) {
    std::mt19937_64 rng(s.sample.seed * 7919 + static_cast<std::uint64_t>(s.impact.velocity));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    RunResult r;
    auto& f = r.fragments;
    f.source = fragkit::Source::simulation;
    double total = 0;
    for (int i = 0; i < 1500; ++i) {
      const double m = kMin * std::pow(1.0 - u(rng), -1.0 / (kTau - 1.0));  // inverse CDF
      f.mass.push_back(m);
      f.sample.push_back(0);
      total += m;
    }
    f.m0 = total;
    f.detection_limit = kMin;
    for (double m : f.mass) f.mass_rel.push_back(m / total);
    return r;
  };
  const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "series" / "fits";
  fs::remove_all(dir);
  SweepParams sp;
  sp.velocities = {50, 60};
  sp.realizations = 2;
  series_fake::Counters c;
  auto r = run_sweep(Scene{}, "S", sp, power_law, series_fake::packing_function(c));
  write_sweep_file(dir / "sweep.h5", r, sp, "S", 0);
  AnalysisParams p;
  p.plots = false;
  auto rep = analyze_sweep(dir / "sweep.h5", dir / "out", p);
  REQUIRE(rep.fits.available);
  REQUIRE_FALSE(rep.fits.rows.empty());
  const auto& pooled = rep.fits.rows.back();
  CHECK(pooled.dataset == "at_and_above_vc");
  INFO(pooled.verdict);
  CHECK(pooled.model != "none");
  CHECK(std::abs(pooled.tau - kTau) < 0.1);
  CHECK(pooled.tau_err > 0);
  CHECK(pooled.tau_err < 0.1);
  CHECK(fs::exists(dir / "out" / "mass_fits.csv"));
  CHECK_THAT(read(dir / "out" / "mass_fits.csv"), Catch::StartsWith(fragkit::fit::csv_header()));
  CHECK_THAT(rep.fit_status, Catch::Contains("at_and_above_vc"));
}

TEST_CASE("Analysis: impacts that stopped at max_time are reported", "[sim][series]") {
  const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "series" / "max_time";
  fs::remove_all(dir);
  series_fake::Counters c;
  auto fake = series_fake::impact_function(c);
  ImpactFunction stops_early = [&](const Scene& s, const Packing& p) {
    auto r = fake(s, p);
    if (s.impact.velocity == 60) r.summary.stop_reason = StopReason::max_time;
    return r;
  };
  SweepParams sp;
  sp.velocities = {40, 50, 60};
  sp.realizations = 2;
  auto r = run_sweep(Scene{}, "S", sp, stops_early, series_fake::packing_function(c));
  write_sweep_file(dir / "sweep.h5", r, sp, "S", 0);
  AnalysisParams p;
  p.plots = false;
  p.fits = false;
  auto rep = analyze_sweep(dir / "sweep.h5", dir / "out", p);
  REQUIRE(rep.warnings.size() == 1);
  CHECK_THAT(rep.warnings[0], Catch::StartsWith("2 of 6 impacts stopped at integration.max_time"));
}
