// Smallest-xmin floor and the xmin-stability diagnostic on discrete samples with known tau,
// with and without the simulations' debris peak (extra single-particle fragments).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "fragkit/error.hpp"
#include "fragkit/fit/generate.hpp"
#include "fragkit/fit/pipeline.hpp"
#include "fragkit/fit/xmin_stability.hpp"
#include "fragkit/gnuplot.hpp"

using namespace fragkit;
using namespace fragkit::fit;
namespace fs = std::filesystem;

namespace {
struct GslOff {
  GslOff() { disable_gsl_abort(); }
} gsl_off;

constexpr double kTau = 1.9;

// n fragments k >= 1 from p(k) = k^-tau / zeta(tau), then `spike` extra single particles.
std::vector<double> debris_sample(std::size_t n, std::size_t spike, std::uint64_t seed,
                                  double tau = kTau) {
  GeneratorSpec g;
  g.discrete = true;
  g.n = n;
  g.tau = tau;
  g.xmin = 1;
  g.seed = seed;
  std::vector<double> k = generate(g);
  k.insert(k.end(), spike, 1.0);
  return k;
}

double ones(const std::vector<double>& v) {
  double c = 0;
  for (double x : v) c += x == 1.0;
  return c;
}

FitOptions pure_with_floor(double floor) {
  FitOptions o;
  o.model = ModelChoice::powerlaw;
  o.scan.xmin_floor = floor;
  return o;
}
}  // namespace

TEST_CASE("Stability: the ladder is 1, 2, 3, 5, 8, 13, 20, ... times the unit",
          "[fit][stability]") {
  const std::vector<double> want = {1, 2, 3, 5, 8, 13, 20, 30, 50, 80, 100, 130, 200, 300};
  auto l = xmin_ladder(1, 300);
  REQUIRE(l.size() == want.size());
  for (std::size_t i = 0; i < want.size(); ++i) CHECK(l[i] == Approx(want[i]));
  auto h = xmin_ladder(0.5, 4);  // 0.5, 1, 1.5, 2.5, 4
  REQUIRE(h.size() == 5);
  CHECK(h[3] == Approx(2.5));
  CHECK(h.back() == Approx(4));
}

TEST_CASE(
    "Floor: a debris spike of single particles traps the KS scan at k = 1, a floor of 2 "
    "recovers tau",
    "[fit][stability]") {
  // 300 power-law fragments (tau = 1.9; about 130 with k >= 2) and 3000 extra singles: 96 %
  // of all fragments single, a tail of ~100 as in the N = 2000 impacts at one velocity.
  // Measured over seeds 1..40: trapped (xmin = 1) 25 times without the floor; with the floor
  // 40 of 40 within 2 sigma of the truth.
  const int seeds = 20;
  int trapped = 0, recovered = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto k = debris_sample(300, 3000, static_cast<std::uint64_t>(seed));
    INFO("seed " << seed << ", singles " << ones(k) << " of " << k.size());
    const DatasetFit a = fit_dataset(k, "no floor", pure_with_floor(0));
    REQUIRE(a.discrete);
    REQUIRE(a.chosen_fit());
    const ModelFit& t = *a.chosen_fit();
    if (t.xmin == 1) {
      ++trapped;  // on the single-particle peak the law is far steeper than the truth
      CHECK(t.tau > 3);
      CHECK(t.tau > kTau + 10 * t.tau_err);
    }
    const DatasetFit b = fit_dataset(k, "floor 2", pure_with_floor(2));
    REQUIRE(b.chosen_fit());
    const ModelFit& f = *b.chosen_fit();
    CHECK(f.xmin >= 2);
    recovered += std::abs(f.tau - kTau) < 2 * f.tau_err;
  }
  CHECK(trapped >= 5);
  CHECK(recovered >= seeds - 1);
}

TEST_CASE(
    "Floor: with a large tail the spike does not trap the scan, and k beats m/M0 in precision",
    "[fit][stability]") {
  // 3000 power-law fragments + 9000 singles; masses m = sum of k particle masses with radii
  // uniform in 1 +- 5 % (m ∝ r^3), fitted as continuous m above the smallest single.
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto k = debris_sample(3000, 9000, seed);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.95, 1.05);
    std::vector<double> m;
    double smallest = 1e9;
    for (double kk : k) {
      double s = 0;
      for (int j = 0; j < static_cast<int>(kk); ++j) s += std::pow(u(rng), 3);
      m.push_back(s);
      if (kk == 1) smallest = std::min(smallest, s);
    }
    const DatasetFit d = fit_dataset(k, "k", pure_with_floor(0));
    FitOptions om = pure_with_floor(0);
    om.detection_limit = smallest;
    const DatasetFit c = fit_dataset(m, "m", om);
    REQUIRE(d.chosen_fit());
    REQUIRE(c.chosen_fit());
    REQUIRE_FALSE(c.discrete);
    INFO("seed " << seed << ": k tau " << d.chosen_fit()->tau << " +- " << d.chosen_fit()->tau_err
                 << " xmin " << d.chosen_fit()->xmin << "; m tau " << c.chosen_fit()->tau << " +- "
                 << c.chosen_fit()->tau_err << " xmin " << c.chosen_fit()->xmin);
    CHECK(d.chosen_fit()->xmin == 2);
    CHECK(std::abs(d.chosen_fit()->tau - kTau) < 2 * d.chosen_fit()->tau_err);
    CHECK(std::abs(c.chosen_fit()->tau - kTau) < 2 * c.chosen_fit()->tau_err);
    // the continuous scan starts above the blurred small-k lattice (m > 4 particles) and keeps
    // far fewer fragments: its error is about twice the discrete one
    CHECK(c.chosen_fit()->xmin > 4);
    CHECK(d.chosen_fit()->tau_err < 0.7 * c.chosen_fit()->tau_err);
  }
}

TEST_CASE("Floor: without a spike the floor costs only precision", "[fit][stability]") {
  const auto k = debris_sample(3000, 0, 4);
  const DatasetFit a = fit_dataset(k, "no floor", pure_with_floor(0));
  const DatasetFit b = fit_dataset(k, "floor 2", pure_with_floor(2));
  REQUIRE(a.chosen_fit());
  REQUIRE(b.chosen_fit());
  CHECK(std::abs(a.chosen_fit()->tau - kTau) < 3 * a.chosen_fit()->tau_err);
  CHECK(std::abs(b.chosen_fit()->tau - kTau) < 3 * b.chosen_fit()->tau_err);
}

TEST_CASE("Stability: a pure discrete power law gives a plateau of every model from k = 1",
          "[fit][stability]") {
  int plateaus = 0, drifts = 0;
  const int seeds = 20;
  for (int seed = 1; seed <= seeds; ++seed) {
    const Sample s = make_sample(debris_sample(3000, 0, 100 + seed));
    StabilityOptions o;
    o.models = {Model::powerlaw};
    const StabilityTable t = xmin_stability(s, "pure", 1, o);
    const StabilityVerdict* v = t.verdict(Model::powerlaw);
    REQUIRE(v);
    plateaus += v->verdict == Stability::plateau;
    drifts += v->verdict == Stability::drift;
    if (seed == 1) {
      CHECK(t.discrete);
      CHECK(v->xmin_ref == 1);
      CHECK(v->rungs >= 5);
      CHECK(std::abs(v->tau_ref - kTau) < 3 * v->tau_ref_err);
    }
  }
  // with |z| > 3 as the drift criterion the false-alarm rate must be small
  CHECK(drifts <= 2);
  CHECK(plateaus >= seeds - 2);
}

TEST_CASE("Stability: the debris spike drifts from k = 1 and is a plateau from the floor",
          "[fit][stability]") {
  const Sample s = make_sample(debris_sample(3000, 9000, 1));
  const StabilityTable from1 = xmin_stability(s, "spike", 1);
  for (Model m : {Model::powerlaw, Model::truncated}) {
    const StabilityVerdict* v = from1.verdict(m);
    REQUIRE(v);
    INFO(v->text);
    CHECK(v->verdict == Stability::drift);
    CHECK(v->xmin_ref == 1);
  }
  const StabilityTable from2 = xmin_stability(s, "spike", 2);
  const StabilityVerdict* v = from2.verdict(Model::powerlaw);
  REQUIRE(v);
  INFO(v->text);
  CHECK(v->verdict == Stability::plateau);
  CHECK(v->xmin_ref == 2);
  CHECK(std::abs(v->tau_ref - kTau) < 3 * v->tau_ref_err);
  // rows: the rungs of each model in order, z = NaN on the reference
  std::size_t pure_rows = 0;
  for (const auto& r : from2.rows)
    if (r.model == Model::powerlaw) {
      if (pure_rows++ == 0) CHECK(r.xmin == 1);
      if (r.xmin == 2) CHECK(std::isnan(r.z));
      if (r.xmin == 3) CHECK(std::isfinite(r.z));
    }
  CHECK(pure_rows >= 5);
}

TEST_CASE("Stability: an exponential cutoff makes the pure law drift, the cutoff model does not",
          "[fit][stability]") {
  GeneratorSpec g;
  g.kind = "cutoff";
  g.discrete = true;
  g.n = 20000;
  g.tau = 1.5;
  g.lambda = 0.02;
  g.seed = 7;
  const Sample s = make_sample(generate(g));
  StabilityOptions o;
  o.models = {Model::powerlaw, Model::cutoff};
  const StabilityTable t = xmin_stability(s, "cutoff", 1, o);
  INFO(t.verdict(Model::powerlaw)->text);
  INFO(t.verdict(Model::cutoff)->text);
  CHECK(t.verdict(Model::powerlaw)->verdict == Stability::drift);
  CHECK(t.verdict(Model::cutoff)->verdict == Stability::plateau);
  CHECK(std::abs(t.verdict(Model::cutoff)->tau_ref - 1.5) <
        3 * t.verdict(Model::cutoff)->tau_ref_err);
}

TEST_CASE("Stability: CSV rows and the plot", "[fit][stability]") {
  const Sample s = make_sample(debris_sample(2000, 0, 9));
  StabilityOptions o;
  o.models = {Model::powerlaw, Model::truncated};
  o.xmin_refs = {2, 3};
  const StabilityTable t = xmin_stability(s, "d", 0, o);
  CHECK(t.verdict(Model::powerlaw)->xmin_ref == 2);
  CHECK(t.verdict(Model::truncated)->xmin_ref == 3);
  const std::string csv = stability_csv_rows(t);
  std::size_t lines = 0;
  for (char c : csv) lines += c == '\n';
  CHECK(lines == t.rows.size());
  CHECK_THAT(csv, Catch::StartsWith("\"d\",powerlaw,1,1,"));
  CHECK_THAT(stability_csv_header(), Catch::StartsWith("dataset,model,xmin,xmin_unit,tau"));
  CHECK_THAT(stability_verdict_csv_rows(t), Catch::Contains("\"d\",truncated,"));
  const std::string gp = stability_gnuplot_script(t, "out.png", "k");
  CHECK_THAT(gp, Catch::Contains("$m1 using 1:2:3 with yerrorlines") &&
                     Catch::Contains("title 'truncated (") && Catch::Contains("$ref using 1:2") &&
                     Catch::Contains("noenhanced"));
  if (fragkit::gnuplot_available()) {
    const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "fit_stability";
    fs::remove_all(dir);
    fs::create_directories(dir);
    auto files = plot_xmin_stability(t, dir, "xmin_stability_d", "k_{min} [particles]", "test");
    REQUIRE(files.size() == 2);
    CHECK(fs::file_size(dir / "xmin_stability_d.png") > 1000);
    for (const auto& e : fs::directory_iterator(dir))
      CHECK_THAT(e.path().filename().string(), !Catch::Contains(".tmp"));
  }
}

TEST_CASE("Stability: bad options name the field and the rule", "[fit][stability]") {
  const Sample s = make_sample(debris_sample(200, 0, 1));
  StabilityOptions o;
  o.xmins = {1, 3, 2};
  CHECK_THROWS_WITH(xmin_stability(s, "x", 1, o), Catch::Contains("StabilityOptions::xmins = 2") &&
                                                      Catch::Contains("strictly ascending"));
  o = {};
  o.xmins = {0};
  CHECK_THROWS_WITH(xmin_stability(s, "x", 1, o), Catch::Contains("every xmin finite and > 0"));
  o = {};
  o.verdict_min_tail = 5;
  CHECK_THROWS_WITH(xmin_stability(s, "x", 1, o),
                    Catch::Contains("verdict_min_tail >= min_tail = 10"));
  o = {};
  o.drift_z = 0;
  CHECK_THROWS_WITH(xmin_stability(s, "x", 1, o), Catch::Contains("StabilityOptions::drift_z = 0"));
  o = {};
  o.xmin_refs = {1};
  CHECK_THROWS_WITH(xmin_stability(s, "x", 1, o), Catch::Contains("one per model (3)"));
  o = {};
  o.models.clear();
  CHECK_THROWS_WITH(xmin_stability(s, "x", 1, o), Catch::Contains("at least one model"));
}
