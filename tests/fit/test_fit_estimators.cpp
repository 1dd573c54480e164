// Maximum-likelihood estimators against samples with known parameters.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "fragkit/error.hpp"
#include "fragkit/fit/estimators.hpp"
#include "fragkit/fit/generate.hpp"
#include "fragkit/fit/xmin_scan.hpp"

using namespace fragkit;
using namespace fragkit::fit;

namespace {
struct GslOff {
  GslOff() { disable_gsl_abort(); }
} gsl_off;

Sample sample(const std::string& kind, std::size_t n, double tau, std::uint64_t seed,
              double xmax = 1e4, double lambda = 1e-2, bool discrete = false, double xmin = 1) {
  GeneratorSpec g;
  g.kind = kind;
  g.n = n;
  g.tau = tau;
  g.seed = seed;
  g.xmax = xmax;
  g.lambda = lambda;
  g.discrete = discrete;
  g.xmin = xmin;
  return make_sample(generate(g));
}
double sd(const std::vector<double>& v) {
  double m = 0, q = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  for (double x : v) q += (x - m) * (x - m);
  return std::sqrt(q / static_cast<double>(v.size() - 1));
}
}  // namespace

TEST_CASE("Pure power law: MLE recovers tau within 3 sigma and sigma = (tau-1)/sqrt(n)",
          "[fit][estimators]") {
  for (double tau : {1.5, 1.9, 2.5}) {
    std::vector<double> est;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      ModelFit f = fit_powerlaw(sample("powerlaw", 2000, tau, seed), 1.0);
      REQUIRE(f.usable());
      CHECK(std::abs(f.tau - tau) < 3.5 * f.tau_err);
      CHECK(f.tau_err == Approx((f.tau - 1) / std::sqrt(2000.0)).epsilon(1e-12));
      est.push_back(f.tau);
    }
    // The scatter over seeds is what the Fisher error predicts (20 seeds: SD known to ~16 %).
    CHECK(sd(est) == Approx((tau - 1) / std::sqrt(2000.0)).epsilon(0.4));
  }
}

TEST_CASE("Truncated power law: tau = 1.0, 0.8 and 1.5 recovered on [1, 1e4]",
          "[fit][estimators]") {
  for (double tau : {1.0, 0.8, 1.5}) {
    std::vector<double> est;
    double err = 0;
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
      Sample s = sample("truncated", 2000, tau, seed);
      ModelFit f = fit_truncated(s, 1.0, 1e4);
      REQUIRE(f.usable());
      CHECK_FALSE(f.at_bound);
      CHECK(std::abs(f.tau - tau) < 3.5 * f.tau_err);
      est.push_back(f.tau);
      err = f.tau_err;
    }
    CHECK(sd(est) == Approx(err).epsilon(0.5));
  }
}

TEST_CASE("Truncated power law: Fisher error at tau = 1 is sqrt(12 / n) / ln(b/a)",
          "[fit][estimators]") {
  // V = L^2/12 at tau = 1 (bounded power law, docs/fitting.md §1): sigma = 1/sqrt(n L^2/12).
  Sample s = sample("truncated", 4000, 1.0, 7, 1e6);
  ModelFit f = fit_truncated(s, 1.0, 1e6);
  REQUIRE(f.usable());
  double L = std::log(1e6);
  CHECK(f.tau_err == Approx(1 / std::sqrt(4000 * L * L / 12)).epsilon(0.02));
}

TEST_CASE("Cutoff power law: tau and lambda recovered within 3.5 sigma", "[fit][estimators]") {
  struct Case {
    double tau, lambda;
  };
  for (Case c : {Case{1.5, 1e-2}, Case{0.5, 1e-2}, Case{2.0, 1e-3}}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      ModelFit f = fit_cutoff(sample("cutoff", 3000, c.tau, seed, 1e4, c.lambda), 1.0);
      REQUIRE(f.usable());
      CHECK_FALSE(f.at_bound);
      CHECK(std::abs(f.tau - c.tau) < 3.5 * f.tau_err);
      CHECK(std::abs(f.lambda - c.lambda) < 3.5 * f.lambda_err);
    }
  }
}

TEST_CASE("Cutoff power law on a pure sample: lambda near 0 and tau equal to the pure fit",
          "[fit][estimators]") {
  Sample s = sample("powerlaw", 3000, 2.0, 11);
  ModelFit p = fit_powerlaw(s, 1.0), c = fit_cutoff(s, 1.0);
  REQUIRE(c.usable());
  CHECK(c.lambda < 3 * c.lambda_err + 1e-9);
  CHECK(c.tau == Approx(p.tau).margin(2 * p.tau_err));
  CHECK(c.log_likelihood >= p.log_likelihood - 1e-6);  // nested: never worse
}

TEST_CASE("Discrete power law: zeta MLE recovers tau, the continuous formula is biased",
          "[fit][estimators]") {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Sample s = sample("powerlaw", 3000, 2.5, seed, 0, 0, true);
    REQUIRE(s.lattice_unit == 1.0);
    ModelFit d = fit_powerlaw_discrete(s, 1.0);
    REQUIRE(d.usable());
    CHECK(std::abs(d.tau - 2.5) < 3.5 * d.tau_err);
    ModelFit c = fit_powerlaw(s, 1.0);
    CHECK(c.tau - 2.5 > 10 * d.tau_err);  // integer data fitted as continuous: far off
  }
  Sample s5 = sample("powerlaw", 3000, 1.8, 3, 0, 0, true, 5);
  ModelFit d5 = fit_powerlaw_discrete(s5, 5.0);
  CHECK(std::abs(d5.tau - 1.8) < 3.5 * d5.tau_err);
}

TEST_CASE("Discrete truncated and cutoff laws recover tau", "[fit][estimators]") {
  Sample t = sample("truncated", 3000, 1.0, 4, 1000, 0, true);
  ModelFit f = fit_truncated_discrete(t, 1.0, 1000);
  REQUIRE(f.usable());
  CHECK(std::abs(f.tau - 1.0) < 3.5 * f.tau_err);
  Sample c = sample("cutoff", 3000, 1.5, 5, 0, 0.02, true);
  ModelFit g = fit_cutoff_discrete(c, 1.0);
  REQUIRE(g.usable());
  CHECK(std::abs(g.tau - 1.5) < 3.5 * g.tau_err);
  CHECK(std::abs(g.lambda - 0.02) < 3.5 * g.lambda_err);
}

TEST_CASE("Scale invariance: multiplying all masses by 1e-12 or 1e12 leaves tau unchanged",
          "[fit][estimators]") {
  GeneratorSpec g;
  g.kind = "truncated";
  g.n = 1500;
  g.tau = 1.2;
  g.xmax = 1e4;
  g.seed = 9;
  std::vector<double> v = generate(g);
  Sample s = make_sample(v);
  ScanOptions o;
  ScanResult r = scan_xmin(s, Model::truncated, o);
  ModelFit base = fit_truncated(s, r.xmin, s.value.back());
  ModelFit base_pl = fit_powerlaw(s, r.xmin), base_c = fit_cutoff(s, r.xmin);
  for (double k : {1e-12, 1e12}) {
    std::vector<double> w = v;
    for (double& x : w) x *= k;
    Sample t = make_sample(w);
    ScanResult rt = scan_xmin(t, Model::truncated, o);
    CHECK(rt.xmin == Approx(r.xmin * k).epsilon(1e-12));  // the same candidate is chosen
    CHECK(fit_truncated(t, rt.xmin, t.value.back()).tau == Approx(base.tau).epsilon(1e-9));
    CHECK(fit_powerlaw(t, rt.xmin).tau == Approx(base_pl.tau).epsilon(1e-9));
    CHECK(fit_cutoff(t, rt.xmin).tau == Approx(base_c.tau).epsilon(1e-5));
  }
}

TEST_CASE("Masses spanning 1e-12 to 1e12: the truncated fit recovers tau = 1",
          "[fit][estimators]") {
  Sample s = sample("truncated", 3000, 1.0, 21, 1e12, 0, false, 1e-12);
  ModelFit f = fit_truncated(s, s.value.front(), s.value.back());
  REQUIRE(f.usable());
  CHECK(std::abs(f.tau - 1.0) < 3.5 * f.tau_err);
  ScanResult pure = scan_xmin(s, Model::powerlaw, ScanOptions{});
  CHECK_FALSE(pure.found);  // a pure law does not describe a bounded tau = 1 sample
}

TEST_CASE(
    "Hard-cutoff guard: no xmin just below the cutoff with a huge tau (poweRlaw/plfit failure)",
    "[fit][xmin]") {
  Sample s = sample("truncated", 5000, 1.0, 2);
  ScanResult r = scan_xmin(s, Model::powerlaw, ScanOptions{});
  CHECK_FALSE(r.found);
  CHECK(r.guarded == r.candidates);
  CHECK_THAT(r.why_not, Catch::Contains("upper-end test"));
  // Without the guard, the KS minimum sits near the cutoff with tau >> 2 (the known failure).
  ScanOptions off;
  off.upper_guard_p = 0;
  ScanResult bad = scan_xmin(s, Model::powerlaw, off);
  REQUIRE(bad.found);
  CHECK(fit_powerlaw(s, bad.xmin).tau > 3);
}

TEST_CASE("xmin scan: finds the start of the power law above a non-power-law body", "[fit][xmin]") {
  // Body: uniform on [0.01, 1); tail: tau = 2.2 above 1. The scan must find xmin near 1.
  GeneratorSpec g;
  g.n = 3000;
  g.tau = 2.2;
  g.seed = 5;
  std::vector<double> v = generate(g);
  for (int i = 0; i < 2000; ++i) v.push_back(0.01 + 0.99 * (i + 0.5) / 2000);
  Sample s = make_sample(v);
  ScanResult r = scan_xmin(s, Model::powerlaw, ScanOptions{});
  REQUIRE(r.found);
  CHECK(r.xmin > 0.8);
  CHECK(r.xmin < 2.0);
  ModelFit f = fit_powerlaw(s, r.xmin);
  CHECK(std::abs(f.tau - 2.2) < 3.5 * f.tau_err);
  ScanOptions floor;
  floor.xmin_floor = 3.0;  // never below the detection limit
  CHECK(scan_xmin(s, Model::powerlaw, floor).xmin >= 3.0);
}

TEST_CASE("Sample: large samples (radix sort) and reused storage give the plain sorted sample",
          "[fit][estimators]") {
  // Wide range (1e-300 .. 1e300, subnormal included) and ties, above the radix threshold.
  std::mt19937_64 rng(3);
  std::vector<double> v;
  for (int i = 0; i < 20000; ++i)
    v.push_back(std::pow(10.0, std::uniform_real_distribution<double>(-300, 300)(rng)));
  for (int i = 0; i < 3000; ++i) v.push_back(v[static_cast<std::size_t>(i) * 5]);
  v.push_back(4.9e-324);
  v.push_back(1.0);
  v.push_back(1.0);
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  Sample reused = make_sample(std::vector<double>{5.0, 7.0, 7.0});  // storage of another sample
  std::vector<double> w = v;
  make_sample_into(w, reused);
  CHECK(w == sorted);  // sorted in place
  Sample fresh = make_sample(v);
  for (const Sample* s : {&fresh, &reused}) {
    std::vector<double> back;
    for (std::size_t i = 0; i < s->distinct(); ++i)
      back.insert(back.end(), static_cast<std::size_t>(s->count[i]), s->value[i]);
    CHECK(back == sorted);
    CHECK(s->total == static_cast<double>(v.size()));
    CHECK(s->log_value.size() == s->distinct());
    CHECK(s->log_value.back() == std::log(s->value.back()));
  }
  CHECK(reused.distinct() == fresh.distinct());
}

TEST_CASE("Estimators: bad ranges and bad values are errors naming the field", "[fit][errors]") {
  Sample s = sample("powerlaw", 100, 2.0, 1);
  CHECK_THROWS_WITH(fit_powerlaw(s, -1.0),
                    Catch::Contains("fit_powerlaw::xmin = -1") && Catch::Contains("xmin > 0"));
  CHECK_THROWS_WITH(fit_truncated(s, 2.0, 1.0),
                    Catch::Contains("fit_truncated::xmax = 1") && Catch::Contains("xmax > xmin"));
  CHECK_THROWS_WITH(fit_powerlaw_discrete(s, 1.0), Catch::Contains("lattice_unit"));
  std::vector<double> bad = {1.0, 2.0, -3.0};
  CHECK_THROWS_WITH(make_sample(bad, "table.csv"), Catch::Contains("table.csv") &&
                                                       Catch::Contains("-3") &&
                                                       Catch::Contains("row 2"));
  CHECK_THROWS_WITH(make_sample(std::vector<double>{}, "t"), Catch::Contains("empty"));
  GeneratorSpec g;
  g.tau = 0.9;
  CHECK_THROWS_WITH(generate(g),
                    Catch::Contains("GeneratorSpec::tau = 0.9") && Catch::Contains("tau > 1"));
  g.kind = "zipf";
  CHECK_THROWS_WITH(generate(g), Catch::Contains("GeneratorSpec::kind = zipf"));
  ScanOptions o;
  o.upper_guard_p = 1.5;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("ScanOptions::upper_guard_p = 1.5"));
}

TEST_CASE("Generator: the same seed gives the same sample", "[fit][generate]") {
  GeneratorSpec g;
  g.kind = "cutoff";
  g.tau = 1.3;
  g.n = 50;
  g.seed = 42;
  CHECK(generate(g) == generate(g));
  GeneratorSpec h = g;
  h.seed = 43;
  CHECK(generate(g) != generate(h));
}

#include "fragkit/fit/alternatives.hpp"
#include "fragkit/fit/binned.hpp"

TEST_CASE("Vuong: a model against itself gives R = 0, the true model wins against a wrong one",
          "[fit][tests]") {
  Sample s = sample("powerlaw", 3000, 2.0, 31);
  ModelFit p = fit_powerlaw(s, 1.0);
  auto lp = [&](double x) { return p.log_density(x); };
  VuongTest self = vuong_test(s, 1.0, INFINITY, lp, lp, "itself");
  CHECK(self.R == 0);
  CHECK(self.p == 1);
  ExponentialFit e = fit_exponential(s, 1.0, INFINITY);
  REQUIRE(e.ok);
  CHECK(e.rate > 0);
  VuongTest v = vuong_test(
      s, 1.0, INFINITY, lp, [&](double x) { return e.log_density(x); }, "exponential");
  CHECK(v.R > 0);
  CHECK(v.p < 1e-6);
  // The log densities are normalised: the sum over the sample equals the log-likelihood.
  CHECK(log_likelihood(s, p) == Approx(p.log_likelihood).epsilon(1e-10));
}

TEST_CASE("Lognormal fit on the full range recovers mu and sigma", "[fit][tests]") {
  GeneratorSpec g;
  g.kind = "lognormal";
  g.mu = -2;
  g.sigma = 0.7;
  g.n = 4000;
  g.seed = 32;
  Sample s = make_sample(generate(g));
  LognormalFit f = fit_lognormal(s, s.value.front(), s.value.back());
  REQUIRE(f.ok);
  CHECK(f.mu == Approx(-2).margin(4 * 0.7 / std::sqrt(4000.0)));
  CHECK(f.sigma == Approx(0.7).margin(4 * 0.7 / std::sqrt(2 * 4000.0)));
}

TEST_CASE("Nested test: LR = 2 (lnL_cutoff - lnL_pure) and p = 1/2 P(chi2_1 > LR)",
          "[fit][tests]") {
  Sample s = sample("cutoff", 2000, 1.5, 33, 0, 0.01);
  ModelFit p = fit_powerlaw(s, 1.0), c = fit_cutoff(s, 1.0);
  NestedTest t = nested_cutoff_test(p, c);
  REQUIRE(t.ok);
  CHECK(t.lr == Approx(2 * (c.log_likelihood - p.log_likelihood)));
  CHECK(t.p < 1e-10);
  ModelFit other = fit_cutoff(s, 2.0);
  CHECK_FALSE(nested_cutoff_test(p, other).ok);  // different tails are not nested
}

TEST_CASE("Log-binned F(m): counts sum to n and density * width * n gives the counts",
          "[fit][binned]") {
  Sample s = sample("powerlaw", 5000, 1.9, 34);
  BinnedDistribution b = log_binned(s, 5);
  double total = 0;
  for (std::size_t k = 0; k < b.count.size(); ++k) {
    total += b.count[k];
    CHECK(b.density[k] * (b.hi[k] - b.lo[k]) * 5000 == Approx(b.count[k]).epsilon(1e-12));
    CHECK(b.hi[k] / b.lo[k] == Approx(std::pow(10.0, 0.2)).epsilon(1e-9));
  }
  CHECK(total == 5000);
  BinnedFit f = fit_binned(b, 1, 1e3);
  REQUIRE(f.ok);
  CHECK(std::abs(f.tau - 1.9) < 0.1);
  CHECK_THROWS_WITH(log_binned(s, 0), Catch::Contains("log_binned::bins_per_decade = 0"));
  BinnedFit few = fit_binned(b, 1e6, 1e7);
  CHECK_FALSE(few.ok);
  CHECK_THAT(few.message, Catch::Contains("need 3"));
}
