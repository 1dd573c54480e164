// The whole fit of a dataset: model choice, tests, bootstrap, goodness of fit, edge cases.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "fragkit/error.hpp"
#include "fragkit/fit/alternatives.hpp"
#include "fragkit/fit/commands.hpp"
#include "fragkit/fit/generate.hpp"
#include "fragkit/fit/pipeline.hpp"

using namespace fragkit;
using namespace fragkit::fit;

namespace {
struct GslOff {
  GslOff() { disable_gsl_abort(); }
} gsl_off;

std::vector<double> gen(const std::string& kind, std::size_t n, double tau, std::uint64_t seed,
                        double lambda = 1e-2, bool discrete = false) {
  GeneratorSpec g;
  g.kind = kind;
  g.n = n;
  g.tau = tau;
  g.seed = seed;
  g.lambda = lambda;
  g.discrete = discrete;
  g.sigma = 0.5;
  return generate(g);
}
const ModelFit& model(const DatasetFit& d, Model m) {
  for (const auto& f : d.models)
    if (f.model == m) return f;
  FAIL("model not reported");
  return d.models.front();
}
}  // namespace

TEST_CASE("Auto: a pure power-law sample gets the pure model with a reason", "[fit][pipeline]") {
  DatasetFit d = fit_dataset(gen("powerlaw", 3000, 1.9, 1), "pl", FitOptions{});
  REQUIRE(d.chosen_fit());
  CHECK(d.chosen_fit()->model == Model::powerlaw);
  CHECK(std::abs(d.chosen_fit()->tau - 1.9) < 3.5 * d.chosen_fit()->tau_err);
  CHECK_THAT(d.reason, Catch::Contains("no significant cutoff"));
  CHECK_FALSE(d.power_law_rejected);
  CHECK(d.models.size() == 3);
  CHECK(d.binned_fit.ok);
  CHECK(std::abs(d.binned_fit.tau - 1.9) < 0.15);  // the literature number, for comparison
}

TEST_CASE("Auto: tau = 1.0 with a hard upper cutoff gets the truncated model, pure does not apply",
          "[fit][pipeline]") {
  GeneratorSpec g;
  g.kind = "truncated";
  g.tau = 1.0;
  g.n = 3000;
  g.xmax = 1e4;
  g.seed = 3;
  DatasetFit d = fit_dataset(generate(g), "tr", FitOptions{});
  const ModelFit& pure = model(d, Model::powerlaw);
  CHECK(pure.status == FitStatus::not_applicable);
  CHECK_THAT(pure.message, Catch::Contains("upper cutoff"));
  REQUIRE(d.chosen_fit());
  CHECK(d.chosen_fit()->model == Model::truncated);
  CHECK(std::abs(d.chosen_fit()->tau - 1.0) < 3.5 * d.chosen_fit()->tau_err);
  CHECK_THAT(d.verdict, Catch::Contains("pure power law does not apply"));
}

TEST_CASE("Auto: tau = 0.8 bounded sample is fitted, pure model says it does not apply",
          "[fit][pipeline]") {
  GeneratorSpec g;
  g.kind = "truncated";
  g.tau = 0.8;
  g.n = 2000;
  g.xmax = 1e3;
  g.seed = 8;
  DatasetFit d = fit_dataset(generate(g), "tr08", FitOptions{});
  CHECK(model(d, Model::powerlaw).status == FitStatus::not_applicable);
  REQUIRE(d.chosen_fit());
  CHECK(std::abs(d.chosen_fit()->tau - 0.8) < 3.5 * d.chosen_fit()->tau_err);
}

TEST_CASE("Auto: an exponential-cutoff sample gets the cutoff model by the nested test",
          "[fit][pipeline]") {
  DatasetFit d = fit_dataset(gen("cutoff", 3000, 1.5, 4, 1e-2), "cut", FitOptions{});
  REQUIRE(d.chosen_fit());
  const ModelFit& c = *d.chosen_fit();
  CHECK(c.model == Model::cutoff);
  CHECK(std::abs(c.tau - 1.5) < 3.5 * c.tau_err);
  CHECK(d.tests.pure_vs_cutoff.ok);
  CHECK(d.tests.pure_vs_cutoff.p < 1e-6);
  CHECK_THAT(d.reason, Catch::Contains("nested LR"));
}

namespace {
// Stretched exponential (Weibull) draws x = scale (-ln U)^(1/beta) above xmin = scale, from a
// fixed 64-bit generator (splitmix64) so the sample is the same everywhere.
std::vector<double> weibull(std::size_t n, double beta, double scale, std::uint64_t seed) {
  std::vector<double> v;
  while (v.size() < n) {
    seed += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = seed;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    const double u = (static_cast<double>(z >> 11) + 0.5) / 9007199254740992.0;
    // Weibull survival exp(-(x/s)^beta), conditioned on x >= s: (x/s)^beta = 1 - ln U
    v.push_back(scale * std::pow(1 - std::log(u), 1 / beta));
  }
  return v;
}
}  // namespace

TEST_CASE("Stretched exponential: the fit recovers beta and scale, the lattice version sums to 1",
          "[fit][tests]") {
  Sample s = make_sample(weibull(20000, 0.4, 2.0, 1));
  StretchedExpFit f = fit_stretched_exp(s, 2.0, INFINITY);
  REQUIRE(f.ok);
  CHECK(f.beta == Approx(0.4).epsilon(0.05));
  // beta and scale are correlated; the conditional survival they give is what matters:
  // ln S(x)/S(2) = -((x/s)^beta - (2/s)^beta), true -((x/2)^0.4 - 1)
  for (double x : {10.0, 100.0, 1000.0}) {
    const double fit = -(std::pow(x / f.scale, f.beta) - std::pow(2.0 / f.scale, f.beta));
    CHECK(fit == Approx(-(std::pow(x / 2.0, 0.4) - 1)).epsilon(0.03));
  }
  std::vector<double> k = weibull(5000, 0.4, 3.0, 2);
  for (double& x : k) x = std::floor(x);  // integers >= 3
  Sample d = make_sample(k);
  REQUIRE(d.lattice_unit == 1);
  StretchedExpFit g = fit_stretched_exp(d, 3.0, 400.0);
  REQUIRE(g.ok);
  double total = 0;
  for (int j = 3; j <= 400; ++j) total += std::exp(g.log_density(j));
  CHECK(total == Approx(1).epsilon(1e-9));
}

TEST_CASE("Verdict: a lognormal sample gets the caveat, a clean power law does not",
          "[fit][pipeline][verdict]") {
  GeneratorSpec g;
  g.kind = "lognormal";
  g.mu = 0;
  g.sigma = 1;
  g.n = 5000;
  g.seed = 3;
  DatasetFit ln = fit_dataset(generate(g), "ln", FitOptions{});
  REQUIRE(ln.chosen_fit());
  CHECK_FALSE(ln.exponent_established);
  CHECK_THAT(ln.caveat, Catch::Contains("lognormal"));
  CHECK_THAT(ln.verdict, Catch::StartsWith("no power-law exponent established"));
  CHECK_THAT(ln.verdict, Catch::Contains("taken as a power law"));  // the value, with the caveat
  CHECK(ln.tests.lognormal_vs_powerlaw.p < 1e-6);                   // genuinely curved
  for (std::size_t n : {2000u, 8000u}) {
    DatasetFit pl = fit_dataset(gen("powerlaw", n, 2.0, 3), "pl", FitOptions{});
    INFO(pl.verdict);
    REQUIRE(pl.chosen_fit());
    CHECK(pl.exponent_established);
    CHECK(pl.caveat.empty());
    CHECK_THAT(pl.verdict, Catch::StartsWith("powerlaw with tau"));
    CHECK(pl.tests.vs_stretched_exp.ok);
    CHECK(pl.tests.vs_lognormal.ok);
  }
  // A stretched exponential sample: no power law is claimed without that caveat or a rejection.
  DatasetFit se = fit_dataset(weibull(5000, 0.3, 1.0, 7), "se", FitOptions{});
  INFO(se.verdict);
  CHECK_FALSE(se.exponent_established);
  CHECK((se.power_law_rejected || se.caveat.find("stretched exponential") != std::string::npos));
}

TEST_CASE("Bootstrap error: tau_err is the bootstrap standard error, Fisher kept beside it",
          "[fit][bootstrap]") {
  // A cutoff sample (true tau = 1.25): the bootstrap error includes the choice of xmin.
  GeneratorSpec g;
  g.kind = "cutoff";
  g.tau = 1.25;
  g.lambda = 1e-3;
  g.n = 1500;
  g.seed = 9;
  FitOptions o;
  o.model = ModelChoice::cutoff;
  o.bootstrap = 30;
  o.gof = 0;
  DatasetFit d = fit_dataset(generate(g), "c", o);
  REQUIRE(d.chosen_fit());
  const ModelFit& f = *d.chosen_fit();
  REQUIRE(f.n_boot >= 27);
  CHECK(f.tau_err == f.boot_err);
  CHECK(f.tau_err_fisher > 0);
  CHECK(f.tau_err_fisher != f.tau_err);
  CHECK_THAT(d.verdict, Catch::Contains("(bootstrap error)"));
  CHECK_THAT(format_report(d), Catch::Contains("±Fisher"));
  // without a bootstrap both are the Fisher error
  o.bootstrap = 0;
  DatasetFit e = fit_dataset(generate(g), "c", o);
  CHECK(e.chosen_fit()->tau_err == e.chosen_fit()->tau_err_fisher);
  CHECK(e.chosen_fit()->tau_err == Approx(f.tau_err_fisher).epsilon(1e-12));
  // the CSV carries both
  std::string csv = csv_rows(d);
  CHECK_THAT(csv_header(), Catch::EndsWith(",message,tau_err_fisher,exponent_established\n"));
  char cell[64];
  std::snprintf(cell, sizeof cell, "%.10g", f.tau_err_fisher);
  CHECK_THAT(csv, Catch::Contains(cell));
  // fragfit compare's z-test uses the same error as the fit reports
  ExponentDifference z = exponent_difference(d, e);
  CHECK(z.err == Approx(std::hypot(f.boot_err, e.chosen_fit()->tau_err_fisher)).epsilon(1e-12));
}

TEST_CASE("A lognormal sample: the pure power law is rejected", "[fit][pipeline]") {
  DatasetFit d = fit_dataset(gen("lognormal", 5000, 0, 3), "ln", FitOptions{});
  REQUIRE(d.chosen_fit());
  CHECK(d.chosen_fit()->model != Model::powerlaw);
  CHECK(d.tests.pure_vs_cutoff.p < 1e-6);
  CHECK_THAT(d.verdict, Catch::Contains("rejected"));
}

TEST_CASE("Integer data get the discrete models", "[fit][pipeline]") {
  DatasetFit d = fit_dataset(gen("powerlaw", 2000, 2.5, 6, 0, true), "counts", FitOptions{});
  CHECK(d.discrete);
  REQUIRE(d.chosen_fit());
  CHECK(d.chosen_fit()->discrete);
  CHECK(std::abs(d.chosen_fit()->tau - 2.5) < 3.5 * d.chosen_fit()->tau_err);
  FitOptions o;
  o.continuous = true;
  o.model = ModelChoice::powerlaw;
  CHECK_FALSE(fit_dataset(gen("powerlaw", 2000, 2.5, 6, 0, true), "counts", o).discrete);
}

TEST_CASE("Unusable data: n < 10, all equal, two values - a result with a reason, no crash",
          "[fit][pipeline]") {
  DatasetFit small = fit_dataset({1, 2, 3, 4, 5, 6, 7}, "small", FitOptions{});
  CHECK(small.chosen < 0);
  for (const auto& f : small.models) CHECK(f.status == FitStatus::unusable);
  CHECK_THAT(small.verdict, Catch::Contains("n = 7 < 10"));
  DatasetFit eq = fit_dataset(std::vector<double>(50, 3.0), "equal", FitOptions{});
  CHECK(eq.chosen < 0);
  CHECK_THAT(eq.verdict, Catch::Contains("all 50 values are equal"));
  std::vector<double> two(40, 1.0);
  for (int i = 0; i < 20; ++i) two[static_cast<std::size_t>(i)] = 2.0;
  CHECK_THAT(fit_dataset(two, "two", FitOptions{}).verdict,
             Catch::Contains("only 2 distinct values"));
}

TEST_CASE("Heavy ties in continuous data are recognised and reported", "[fit][pipeline]") {
  std::vector<double> v = gen("powerlaw", 3000, 2.0, 12);
  for (double& x : v)
    x = std::round(x * 10) / 10 + 0.05;  // rounded to 0.1, off the integer lattice
  DatasetFit d = fit_dataset(v, "ties", FitOptions{});
  CHECK_FALSE(d.discrete);
  bool warned = false;
  for (const auto& w : d.warnings) warned |= w.find("heavy ties") != std::string::npos;
  CHECK(warned);
  CHECK(d.chosen_fit() != nullptr);
}

TEST_CASE("Bootstrap: interval covers the true tau, is reproducible and thread-count independent",
          "[fit][bootstrap]") {
  std::vector<double> v = gen("powerlaw", 800, 2.0, 13);
  FitOptions o;
  o.model = ModelChoice::powerlaw;
  o.bootstrap = 60;
  o.gof = 0;
  o.seed = 5;
  o.threads = 2;
  DatasetFit a = fit_dataset(v, "b", o);
  REQUIRE(a.chosen_fit());
  const ModelFit& f = *a.chosen_fit();
  CHECK(f.n_boot >= 54);
  CHECK(f.ci_low < 2.0);
  CHECK(f.ci_high > 2.0);
  CHECK(f.boot_err >= 0.6 * f.tau_err_fisher);  // includes the spread of the xmin choice
  // At a fixed xmin the bootstrap error is the Fisher error (60 resamples: within ~25 %).
  FitOptions fixed = o;
  fixed.xmin = 1.0;
  DatasetFit x = fit_dataset(v, "b", fixed);
  CHECK(x.chosen_fit()->boot_err == Approx(x.chosen_fit()->tau_err_fisher).epsilon(0.3));
  o.threads = 1;
  DatasetFit b = fit_dataset(v, "b", o);
  CHECK(b.chosen_fit()->ci_low == f.ci_low);
  CHECK(b.chosen_fit()->ci_high == f.ci_high);
  CHECK(b.chosen_fit()->tau_err == f.tau_err);  // the bootstrap error, bit for bit
  CHECK(b.chosen_fit()->boot_err == f.boot_err);
  // and the goodness of fit, seeded per synthetic sample as well
  o.gof = 40;
  o.threads = 2;
  const double p2 = fit_dataset(v, "b", o).chosen_fit()->p_value;
  o.threads = 1;
  CHECK(fit_dataset(v, "b", o).chosen_fit()->p_value == p2);
  o.gof = 0;
  o.seed = 6;
  CHECK(fit_dataset(v, "b", o).chosen_fit()->ci_low != f.ci_low);
}

TEST_CASE("Goodness of fit: a pure sample passes, a lognormal forced into a pure law fails",
          "[fit][bootstrap]") {
  FitOptions o;
  o.model = ModelChoice::powerlaw;
  o.xmin = 1.0;
  o.gof = 100;
  o.seed = 3;
  DatasetFit good = fit_dataset(gen("powerlaw", 1000, 2.0, 14), "good", o);
  REQUIRE(good.chosen_fit());
  CHECK(good.chosen_fit()->n_gof == 100);
  CHECK(good.chosen_fit()->p_value > 0.1);
  std::vector<double> ln = gen("lognormal", 1000, 0, 15);
  for (double& x : ln) x *= 10;  // most mass above xmin = 1
  DatasetFit guarded = fit_dataset(ln, "bad", o);
  CHECK(guarded.chosen < 0);  // the upper-end guard already refuses the pure law
  CHECK_THAT(guarded.verdict, Catch::Contains("upper cutoff"));
  o.scan.upper_guard_p = 0;  // without it, the goodness-of-fit test must reject
  DatasetFit bad = fit_dataset(ln, "bad", o);
  REQUIRE(bad.chosen_fit());
  CHECK(bad.chosen_fit()->p_value <= 0.1);
  CHECK(bad.power_law_rejected);
  CHECK_THAT(bad.verdict, Catch::Contains("goodness of fit"));
}

TEST_CASE("Exclude largest and detection limit options act on the data", "[fit][pipeline]") {
  std::vector<double> v = gen("powerlaw", 500, 2.0, 16);
  FitOptions o;
  o.model = ModelChoice::powerlaw;
  o.exclude_largest = true;
  DatasetFit d = fit_dataset(v, "x", o);
  CHECK(d.n == 499);
  o.exclude_largest = false;
  o.detection_limit = 2.0;
  DatasetFit e = fit_dataset(v, "x", o);
  CHECK(e.chosen_fit()->xmin >= 2.0);
}

TEST_CASE("Pooled fit: a shared tau from two samples of the same law", "[fit][pipeline]") {
  std::vector<std::vector<double>> v = {gen("powerlaw", 1500, 1.8, 17),
                                        gen("powerlaw", 1500, 1.8, 18)};
  FitOptions o;
  o.model = ModelChoice::powerlaw;
  std::vector<DatasetFit> fits = {fit_dataset(v[0], "a", o), fit_dataset(v[1], "b", o)};
  ModelFit p = fit_pooled(fits, v, Model::powerlaw);
  REQUIRE(p.usable());
  CHECK(p.n_tail == fits[0].chosen_fit()->n_tail + fits[1].chosen_fit()->n_tail);
  CHECK(std::abs(p.tau - 1.8) < 3.5 * p.tau_err);
}

TEST_CASE("Fit options: bad values are errors naming the field, value and rule", "[fit][errors]") {
  CHECK_THROWS_WITH(parse_model_choice("banana"),
                    "FitOptions::model = 'banana'. Violated constraint: one of auto, powerlaw, "
                    "truncated, cutoff, all");
  CHECK_THROWS_WITH(parse_xmin("-3"), Catch::Contains("FitOptions::xmin = '-3'") &&
                                          Catch::Contains("'auto' or a finite number > 0"));
  CHECK_THROWS_WITH(parse_xmin("abc"), Catch::Contains("FitOptions::xmin = 'abc'"));
  FitOptions o;
  CHECK_THROWS_WITH(parse_xmax("0", o), Catch::Contains("FitOptions::xmax = '0'"));
  o.threads = 0;
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("FitOptions::threads = 0"));
  FitOptions p;
  p.detection_limit = 1e-3;
  p.xmin = 1e-4;
  CHECK_THROWS_WITH(fit_dataset(gen("powerlaw", 100, 2, 1), "t", p),
                    Catch::Contains("detection limit"));
  FitOptions q;
  q.xmin = 1e9;
  CHECK_THROWS_WITH(fit_dataset(gen("powerlaw", 100, 3, 1), "t", q),
                    Catch::Contains("largest value"));
  FitOptions r;
  r.model = ModelChoice::truncated;
  r.xmax_mode = XmaxMode::none;
  CHECK_THROWS_WITH(r.validate(), Catch::Contains("FitOptions::xmax = none"));
}

TEST_CASE("Goodness of fit draws from the truncated and cutoff models: correct models pass",
          "[fit][bootstrap]") {
  FitOptions o;
  o.xmin = 1.0;
  o.gof = 30;
  o.seed = 9;
  GeneratorSpec g;
  g.kind = "truncated";
  g.tau = 1.0;
  g.xmax = 1e3;
  g.n = 800;
  g.seed = 19;
  o.model = ModelChoice::truncated;
  DatasetFit t = fit_dataset(generate(g), "t", o);
  REQUIRE(t.chosen_fit());
  CHECK(t.chosen_fit()->n_gof == 30);
  CHECK(t.chosen_fit()->p_value > 0.05);
  g.kind = "cutoff";
  g.tau = 1.5;
  g.lambda = 0.02;
  g.seed = 20;
  o.model = ModelChoice::cutoff;
  DatasetFit c = fit_dataset(generate(g), "c", o);
  REQUIRE(c.chosen_fit());
  CHECK(c.chosen_fit()->n_gof == 30);
  CHECK(c.chosen_fit()->p_value > 0.05);
}

TEST_CASE("Bootstrap coverage: the 95 % interval covers the true tau in about 95 % of samples",
          "[fit][bootstrap][slow]") {
  int covered = 0;
  const int trials = 40;
  for (int k = 0; k < trials; ++k) {
    FitOptions o;
    o.model = ModelChoice::powerlaw;
    o.bootstrap = 200;
    o.gof = 0;
    o.seed = static_cast<std::uint64_t>(100 + k);
    DatasetFit d =
        fit_dataset(gen("powerlaw", 1000, 2.0, static_cast<std::uint64_t>(200 + k)), "cov", o);
    REQUIRE(d.chosen_fit());
    covered += d.chosen_fit()->ci_low <= 2.0 && 2.0 <= d.chosen_fit()->ci_high;
  }
  CHECK(covered >= 33);  // binomial(40, 0.95): P(covered < 34) ~ 0.5 %
}

TEST_CASE("Integer data: the discrete alternatives are normalised and judge correctly",
          "[fit][pipeline]") {
  std::vector<double> v = gen("powerlaw", 2000, 2.2, 106, 0, true);
  Sample s = make_sample(v);
  REQUIRE(s.lattice_unit == 1.0);
  LognormalFit ln = fit_lognormal(s, 1.0, INFINITY);
  ExponentialFit ex = fit_exponential(s, 1.0, INFINITY);
  REQUIRE(ln.ok);
  REQUIRE(ex.ok);
  double sum_ln = 0, sum_ex = 0;
  for (int k = 1; k < 200000; ++k) {
    sum_ln += std::exp(ln.log_density(k));
    sum_ex += std::exp(ex.log_density(k));
  }
  CHECK(sum_ln == Approx(1).margin(1e-3));  // the rest lies beyond k = 2e5
  CHECK(sum_ex == Approx(1).epsilon(1e-9));
  DatasetFit pl = fit_dataset(v, "counts", FitOptions{});
  CHECK_FALSE(pl.power_law_rejected);
  // Lognormal counts (rounded to integers): the pure power law must be rejected (as for
  // continuous data, a cutoff power law can describe the tail as well as the lognormal).
  std::vector<double> w;
  GeneratorSpec g;
  g.kind = "lognormal";
  g.mu = 3;
  g.sigma = 0.8;
  g.n = 3000;
  g.seed = 5;
  for (double x : generate(g)) w.push_back(std::max(1.0, std::round(x)));
  DatasetFit lnd = fit_dataset(w, "lncounts", FitOptions{});
  REQUIRE(lnd.discrete);
  REQUIRE(lnd.chosen_fit());
  CHECK(lnd.chosen_fit()->model != Model::powerlaw);
  CHECK(lnd.tests.pure_vs_cutoff.p < 1e-6);
  CHECK_THAT(lnd.verdict, Catch::Contains("rejected"));
  CHECK(lnd.tests.vs_lognormal.ok);
}
