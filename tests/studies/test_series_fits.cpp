// F(m) fits of a sweep in particles (discrete) and in m/M0, the kmin floor and the
// xmin-stability outputs, on synthetic sweeps with a known exponent and a debris peak;
// `fragsim analyze --mass-unit particles` end to end.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fragkit/error.hpp"
#include "fragkit/fit/generate.hpp"
#include "fragkit/studies/series_analysis.hpp"
#include "fragkit/studies/sweep_file.hpp"
#include "series_fake.hpp"

using namespace fragkit::sim;
namespace fs = std::filesystem;

namespace {

constexpr double kTau = 1.9;
constexpr double kParticleMass = 1e-6;  // [kg]

// Each impact: 300 fragments with k particles from the discrete law p(k) = k^-1.9 / zeta(1.9)
// plus 2000 extra single particles (the debris peak, ~95 % single fragments in all). Every
// particle weighs kParticleMass; fragment i's mass is k m (1 + spread (-1)^i), so that
// mass / (k x mean particle mass) - 1 = +-spread exactly. With n_particles = false the table
// has no n_particles column.
ImpactFunction debris_impact(double spread, bool n_particles = true) {
  return [spread, n_particles](const Scene& s, const Packing&) {
    fragkit::fit::GeneratorSpec g;
    g.discrete = true;
    g.n = 300;
    g.tau = kTau;
    g.xmin = 1;
    g.seed = s.sample.seed * 131 + static_cast<std::uint64_t>(s.impact.velocity);
    std::vector<double> k = fragkit::fit::generate(g);
    k.insert(k.end(), 2000, 1.0);
    RunResult r;
    auto& f = r.fragments;
    f.source = fragkit::Source::simulation;
    double n = 0;
    for (double x : k) n += x;
    f.m0 = n * kParticleMass;
    f.detection_limit = kParticleMass * (1 - spread);
    for (std::size_t i = 0; i < k.size(); ++i) {
      const double m = k[i] * kParticleMass * (1 + (i % 2 ? -spread : spread));
      f.mass.push_back(m);
      f.mass_rel.push_back(m / f.m0);
      f.sample.push_back(0);
      if (n_particles) {
        f.n_particles.push_back(static_cast<std::int64_t>(k[i]));
        f.velocity.push_back({0.0, 0.0, -s.impact.velocity});
        f.phi.push_back(0.0);
      }
    }
    r.summary.particles = static_cast<std::int64_t>(n);
    r.summary.stop_reason = StopReason::quiet;
    return r;
  };
}

fs::path debris_sweep(const std::string& name, double spread, bool n_particles = true) {
  const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "series_fits" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  SweepParams sp;
  sp.velocities = {50, 60};
  sp.realizations = 1;
  sp.jobs = 1;
  series_fake::Counters c;
  auto r = run_sweep(Scene{}, "S", sp, debris_impact(spread, n_particles),
                     series_fake::packing_function(c));
  write_sweep_file(dir / "sweep.h5", r, sp, "S", 0);
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

// Fields of the mass_fit_summary.csv row of (dataset, model); empty when missing.
std::vector<std::string> summary_row(const std::string& csv, const std::string& dataset,
                                     const std::string& model) {
  std::istringstream is(csv);
  std::string line;
  while (std::getline(is, line)) {
    std::vector<std::string> f;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (f.size() > 5 && f[0] == dataset && f[4] == model) return f;
  }
  return {};
}

int run(const std::string& cmd) { return std::system(cmd.c_str()); }

}  // namespace

TEST_CASE("Series fits: particle_mass_spread measures mass / (k x mean particle mass)",
          "[sim][series]") {
  const auto f = read_sweep_file(debris_sweep("spread", 0.01) / "sweep.h5");
  const auto s = particle_mass_spread(f);
  REQUIRE(s.available);
  REQUIRE(s.classes.size() == 3);
  std::int64_t total = 0;
  for (const auto& c : s.classes) {
    total += c.fragments;
    if (c.fragments == 0) continue;
    CHECK(c.rms == Approx(0.01).epsilon(1e-9));
    CHECK(c.max_abs == Approx(0.01).epsilon(1e-9));
  }
  CHECK(total == static_cast<std::int64_t>(f.fragments.size()));
  CHECK(s.classes[0].fragments > 2 * 2000);  // at least the spike of every impact
  CHECK_THAT(s.text, Catch::Contains("k = 1: rms 0.01, max 0.01"));
}

TEST_CASE(
    "Series fits: in particles the floor recovers tau above the debris peak, the k = 1 rung shows "
    "the peak",
    "[sim][series]") {
  const fs::path dir = debris_sweep("particles", 0.0);
  AnalysisParams p;
  p.plots = false;
  REQUIRE(p.mass_unit == MassUnit::auto_);  // particles: the table has n_particles
  REQUIRE(p.kmin_floor == 2);
  auto rep = analyze_sweep(dir / "sweep.h5", dir / "out", p);
  REQUIRE(rep.fits.available);
  const auto& pooled = rep.fits.rows.back();
  CHECK(pooled.dataset == "at_and_above_vc");
  CHECK(pooled.unit == "particles");
  INFO(pooled.verdict << " | " << pooled.stability_text);
  CHECK(pooled.xmin >= 2);
  CHECK(std::abs(pooled.tau - kTau) < 2 * pooled.tau_err);
  CHECK(pooled.stability == "plateau");
  CHECK_THAT(read(dir / "out" / "mass_fits.txt"), Catch::Contains("# F(m) fits in particles"));
  CHECK(fs::exists(dir / "out" / "xmin_stability_verdicts.csv"));
  // the rung k = 1 (below the floor, outside the verdict) fits the debris peak: far too steep
  std::istringstream is(read(dir / "out" / "xmin_stability.csv"));
  std::string line;
  bool seen = false;
  while (std::getline(is, line)) {
    if (line.rfind("\"at_and_above_vc\",powerlaw,1,1,", 0) != 0) continue;
    std::vector<std::string> c;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) c.push_back(cell);
    REQUIRE(c.size() == 11);
    INFO(line);
    CHECK(std::stod(c[4]) > kTau + 10 * std::stod(c[5]));
    CHECK(c[10] == "0");
    seen = true;
  }
  CHECK(seen);
}

TEST_CASE(
    "Series fits: the mass unit fits m/M0 with continuous estimators and the floor in particle "
    "masses",
    "[sim][series]") {
  const fs::path dir = debris_sweep("mass", 0.01);
  AnalysisParams p;
  p.plots = false;
  p.mass_unit = MassUnit::mass;
  auto rep = analyze_sweep(dir / "sweep.h5", dir / "out", p);
  const auto& pooled = rep.fits.rows.back();
  CHECK(pooled.unit == "m/M0");
  const std::string fits = read(dir / "out" / "mass_fits.txt");
  CHECK_THAT(fits, Catch::Contains("# F(m) fits in m/M0 (continuous estimators)"));
  CHECK_THAT(fits, Catch::Contains("at_and_above_vc: n = ") && Catch::Contains(", continuous"));
  // the floor (2 - 1/2) mean particle masses: every fitted xmin holds at least 2 particles
  const auto f = read_sweep_file(dir / "sweep.h5");
  double inv_n = 0, impacts = 0;  // mean of 1/N over the impacts at and above v_c
  for (std::size_t i = 0; i < f.impacts(); ++i)
    if (f.velocity[i] >= rep.aggregates.critical.v_c) {
      inv_n += 1.0 / static_cast<double>(f.particles[i]);
      impacts += 1;
    }
  REQUIRE(impacts > 0);
  inv_n /= impacts;
  CHECK(pooled.xmin >= 1.5 * inv_n * (1 - 1e-12));
  const auto row =
      summary_row(read(dir / "out" / "mass_fit_summary.csv"), "at_and_above_vc", "powerlaw");
  REQUIRE(row.size() > 5);  // the floor: 1.5 mean particle masses, or one particle's mass if larger
  CHECK(std::stod(row[3]) ==
        Approx(std::max(1.5 * inv_n, f.fragments_relative_to_impact().detection_limit_rel())));
}

TEST_CASE("Series fits: bad options and a table without n_particles are named", "[sim][series]") {
  CHECK_THROWS_WITH(
      parse_mass_unit("grams"),
      Catch::Contains("AnalysisParams::mass_unit = 'grams'") && Catch::Contains("'particles'"));
  CHECK(parse_mass_unit("mass") == MassUnit::mass);
  CHECK(std::string(to_string(MassUnit::particles)) == "particles");
  AnalysisParams p;
  p.kmin_floor = 0;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("AnalysisParams::kmin_floor = 0") &&
                                      Catch::Contains("1 <= kmin_floor <= 1000000 [particles]"));
  CHECK(parse_mass_unit("auto") == MassUnit::auto_);
  const fs::path dir = debris_sweep("no_n_particles", 0.0, false);
  p = {};
  p.plots = false;
  p.mass_unit = MassUnit::particles;
  CHECK_THROWS_WITH(
      analyze_sweep(dir / "sweep.h5", dir / "out", p),
      Catch::Contains("no n_particles column") && Catch::Contains("--mass-unit mass"));
  p.mass_unit = MassUnit::auto_;  // falls back to m/M0 without n_particles
  p.stability = false;
  const auto rep = analyze_sweep(dir / "sweep.h5", dir / "out", p);
  REQUIRE_FALSE(rep.fits.rows.empty());
  CHECK(rep.fits.rows.back().unit == "m/M0");
  CHECK_FALSE(fs::exists(dir / "out" / "xmin_stability.csv"));
}

TEST_CASE("Series fits: fragsim analyze --mass-unit particles end to end", "[sim][series]") {
  const fs::path dir = debris_sweep("cli", 0.0);
  const std::string exe = FRAGKIT_FRAGSIM;
  const fs::path out = dir / "analysis", log = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = "'" + exe + "' analyze '" + (dir / "sweep.h5").string() + "' --out '" +
                          out.string() +
                          "' --mass-unit particles --kmin-floor 2 --bootstrap 10 --no-plots > '" +
                          log.string() + "' 2> '" + err.string() + "'";
  REQUIRE(run(cmd) == 0);
  const std::string text = read(log);
  INFO(text << read(err));
  CHECK_THAT(text, Catch::Contains("in particles") && Catch::Contains("xmin stability: plateau"));
  const auto row = summary_row(read(out / "mass_fit_summary.csv"), "at_and_above_vc", "powerlaw");
  REQUIRE(row.size() > 14);
  CHECK(row[2] == "particles");
  CHECK(row[3] == "2");
  const double tau = std::stod(row[6]), err_tau = std::stod(row[7]);
  CHECK(std::abs(tau - kTau) < 2 * err_tau);
  CHECK(std::stod(row[8]) >= 2);
  CHECK(row[13] == "plateau");
  CHECK(fs::exists(out / "xmin_stability.csv"));
  CHECK_FALSE(fs::exists(
      out / "xmin_stability_at_and_above_vc.png"));  // --no-plots (plots: test_series_analysis)
  for (const auto& e : fs::directory_iterator(out))
    CHECK_THAT(e.path().filename().string(), !Catch::Contains(".tmp"));

  // bad values on the command line: one line naming the option, non-zero exit
  CHECK(run("'" + exe + "' analyze '" + (dir / "sweep.h5").string() + "' --out '" + out.string() +
            "' --mass-unit grams 2> '" + err.string() + "'") != 0);
  CHECK_THAT(read(err),
             Catch::StartsWith("fragsim analyze --mass-unit: grams not in {auto,particles,mass}"));
  CHECK(run("'" + exe + "' analyze '" + (dir / "sweep.h5").string() + "' --out '" + out.string() +
            "' --kmin-floor 0 2> '" + err.string() + "'") != 0);
  CHECK_THAT(read(err),
             Catch::StartsWith("fragsim analyze --kmin-floor: a particle count >= 1, not 0"));
}
