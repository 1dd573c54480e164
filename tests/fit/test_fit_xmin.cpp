// The xmin scan: every distinct value is a candidate; the pruned search finds the same
// minimum as the plain one; both agree with R poweRlaw's estimate_xmin on fixed samples.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fragkit/fit/estimators.hpp"
#include "fragkit/fit/generate.hpp"
#include "fragkit/fit/xmin_scan.hpp"
#include "numeric.hpp"  // private: the screening exponential of the pure-law scan

using namespace fragkit::fit;

namespace {
struct GslOff {
  GslOff() { disable_gsl_abort(); }
} gsl_off;

std::vector<double> draw(const std::string& kind, std::size_t n, double tau, std::uint64_t seed,
                         double xmin = 1, bool discrete = false) {
  GeneratorSpec g;
  g.kind = kind;
  g.n = n;
  g.tau = tau;
  g.xmin = xmin;
  g.seed = seed;
  g.discrete = discrete;
  g.lambda = 2e-3;
  g.mu = 0;
  g.sigma = 1;
  return generate(g);
}

// A lognormal body below a power-law tail, rounded to 3 significant digits (many ties).
Sample tied_continuous(std::uint64_t seed, const std::string& tail_kind = "powerlaw") {
  std::vector<double> v = draw("lognormal", 500, 0, seed);
  for (double x : draw(tail_kind, 500, 2.2, seed + 1, 2.0)) v.push_back(x);
  for (double& x : v) {
    const double p = std::pow(10.0, std::floor(std::log10(x)) - 2);
    x = std::round(x / p) * p;
  }
  return make_sample(v);
}

// Integer counts: a rounded lognormal body (>= 1) below a discrete power law from k = 5.
Sample tied_discrete(std::uint64_t seed, const std::string& tail_kind = "powerlaw") {
  std::vector<double> v = draw("lognormal", 600, 0, seed);
  for (double& x : v) x = std::max(1.0, std::round(3 * x));
  for (double x : draw(tail_kind, 600, 2.0, seed + 1, 5.0, true)) v.push_back(x);
  return make_sample(v);
}

std::vector<double> read_values(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

double field(const std::string& line, const std::string& key) {
  const auto p = line.find(key + "=");
  REQUIRE(p != std::string::npos);
  return std::stod(line.substr(p + key.size() + 1));
}
}  // namespace

TEST_CASE("xmin scan: every occupied distinct value with a large enough tail is a candidate",
          "[fit][xmin]") {
  Sample s = tied_continuous(3);
  ScanOptions o;
  ScanResult r = scan_xmin(s, Model::powerlaw, o);
  double need = static_cast<double>(effective_min_tail(o, s.total)), tail = 0;
  std::size_t expect = 0;
  for (std::size_t i = s.distinct(); i-- > 0;) {
    tail += s.count[i];
    expect += tail >= need && i + 1 < s.distinct();
  }
  CHECK(r.candidates == expect);
  CHECK(r.candidates > 500);  // no grid: the old scan capped discrete scans at 40 candidates
  Sample d = tied_discrete(5);
  ScanResult rd = scan_xmin(d, Model::cutoff, o);
  CHECK(rd.candidates > 10);  // the old cutoff scan of integer data tried at most 10
}

TEST_CASE("xmin scan: no candidate gives a reason, for every model and kind, and returns",
          "[fit][xmin]") {
  // A sweep's velocity with a handful of equal fragments, or a floor above the data: the
  // pruned scans once looped for ever here (an unsigned nc - 1 with nc = 0).
  const Sample equal = make_sample(std::vector<double>(80, 3.0));
  Sample above = tied_continuous(7);
  ScanOptions floor_high;
  floor_high.xmin_floor = 1e9;
  for (Model m : {Model::powerlaw, Model::truncated, Model::cutoff})
    for (const auto& [s, o] : {std::pair{equal, ScanOptions{}}, std::pair{above, floor_high}}) {
      const ScanResult r = scan_xmin(s, m, o);
      CHECK(r.candidates == 0);
      CHECK_FALSE(r.found);
      CHECK_THAT(r.why_not, Catch::Contains("no xmin candidate"));
    }
}

TEST_CASE("xmin scan: the pruned search finds the plain scan's minimum for every model and kind",
          "[fit][xmin]") {
  ScanOptions pruned, plain;
  plain.prune = false;
  for (std::uint64_t seed : {1u, 2u}) {
    for (const char* tail : {"powerlaw", "cutoff"}) {
      for (bool discrete : {false, true}) {
        Sample s = discrete ? tied_discrete(10 * seed, tail) : tied_continuous(10 * seed, tail);
        for (Model m : {Model::powerlaw, Model::truncated, Model::cutoff}) {
          INFO("seed " << seed << ", tail " << tail << ", discrete " << discrete << ", model "
                       << to_string(m));
          ScanResult a = scan_xmin(s, m, pruned), b = scan_xmin(s, m, plain);
          REQUIRE(a.found == b.found);
          CHECK(a.candidates == b.candidates);
          CHECK(a.guarded == b.guarded);
          if (!a.found) continue;
          CHECK(a.xmin == b.xmin);
          // closed-form fits agree to rounding; the others are Brent minima (tau to ~1e-7)
          const bool closed = m != Model::cutoff && !discrete;
          CHECK(a.ks == Approx(b.ks).epsilon(closed ? 1e-9 : 1e-5));
        }
      }
    }
  }
}

TEST_CASE("xmin scan: the screening exponential is within its stated bound of std::exp",
          "[fit][xmin]") {
  double worst = 0;
  for (int k = 0; k <= 2000000; ++k) {
    const double t = -708.0 * k / 2000000.0;
    worst = std::max(worst, std::abs(fragkit::fit::detail::exp_nonpositive(t) / std::exp(t) - 1));
  }
  for (double t : {0.0, -1e-300, -1e-17, -0.34657359027997264, -0.34657359027997270, -1.0, -745.0})
    if (std::exp(t) > 1e-300)
      worst = std::max(worst, std::abs(fragkit::fit::detail::exp_nonpositive(t) / std::exp(t) - 1));
  CHECK(worst < fragkit::fit::detail::kExpNonpositiveRelError);
  CHECK(fragkit::fit::detail::exp_nonpositive(-800.0) < 1e-300);
}

TEST_CASE("xmin scan: on bootstrap resamples (values left empty) pruned and plain agree",
          "[fit][xmin][bootstrap]") {
  // A resample holds the distinct values of the data with new counts, about a third of them
  // 0: the pure-law scan works on the occupied values only and screens its KS sums in blocks.
  ScanOptions pruned, plain;
  plain.prune = false;
  std::mt19937_64 rng(7);
  for (int kind = 0; kind < 3; ++kind) {
    Sample s = kind == 0   ? make_sample(draw("powerlaw", 2000, 1.9, 21))
               : kind == 1 ? tied_continuous(22)
                           : tied_discrete(23);
    std::vector<double> rank;  // data point -> index of its distinct value
    for (std::size_t i = 0; i < s.distinct(); ++i)
      rank.insert(rank.end(), static_cast<std::size_t>(s.count[i]), static_cast<double>(i));
    std::uniform_int_distribution<std::size_t> pick(0, rank.size() - 1);
    for (int r = 0; r < 3; ++r) {
      Sample b = s;
      std::fill(b.count.begin(), b.count.end(), 0.0);
      for (std::size_t t = 0; t < rank.size(); ++t)
        b.count[static_cast<std::size_t>(rank[pick(rng)])] += 1;
      for (Model m : {Model::powerlaw, Model::truncated, Model::cutoff}) {
        // the pure law (whose scan screens) on every resample; the truncated law on one
        // resample of the tied samples (the cutoff's plain scan is slow: the test above)
        if (m != Model::powerlaw && (kind == 0 || r > 0 || m == Model::cutoff)) continue;
        INFO("kind " << kind << ", resample " << r << ", model " << to_string(m));
        ScanResult x = scan_xmin(b, m, pruned), y = scan_xmin(b, m, plain);
        REQUIRE(x.found == y.found);
        CHECK(x.candidates == y.candidates);
        CHECK(x.guarded == y.guarded);
        if (!x.found) continue;
        CHECK(x.xmin == y.xmin);
        CHECK(x.ks == Approx(y.ks).epsilon(m != Model::cutoff && kind < 2 ? 1e-9 : 1e-5));
      }
    }
  }
}

TEST_CASE("xmin scan: same xmin and exponent as R poweRlaw's estimate_xmin on fixed samples",
          "[fit][xmin][poweRlaw]") {
  const std::string dir = FRAGKIT_TEST_DATA_DIR "/xmin/";
  std::ifstream ref(dir + "poweRlaw_reference.txt");
  REQUIRE(ref.good());
  int checked = 0;
  for (std::string line; std::getline(ref, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream w(line);
    std::string file;
    w >> file;
    INFO(line);
    Sample s = make_sample(read_values(dir + file));
    const bool discrete = line.find(" discrete ") != std::string::npos;
    REQUIRE((s.lattice_unit > 0) == discrete);
    ScanOptions o;
    o.min_tail = 2;  // poweRlaw has no minimum tail
    ScanResult r = scan_xmin(s, Model::powerlaw, o);
    REQUIRE(r.found);
    CHECK(r.xmin == Approx(field(line, "xmin")).epsilon(1e-12));
    ModelFit f = fit_model(s, Model::powerlaw, r.xmin, INFINITY);
    // the exponent to a small fraction of its error (poweRlaw's optimiser stops near 1e-6)
    CHECK(std::abs(f.tau - field(line, "alpha")) < 0.01 * f.tau_err);
    CHECK(f.n_tail == field(line, "ntail"));
    // Discrete: the same KS distance (both over every integer of the tail), up to the 1e-6
    // by which the exponents differ. Continuous: poweRlaw compares P(x_i) with (i-1)/n only;
    // the supremum here also takes i/n, so it is not smaller.
    if (discrete)
      CHECK(r.ks == Approx(field(line, "ks")).margin(2e-6));
    else
      CHECK(r.ks >= field(line, "ks") - 2e-6);
    // and with the default minimum tail of 50 points the answer is the same here
    CHECK(scan_xmin(s, Model::powerlaw, ScanOptions{}).xmin == r.xmin);
    ++checked;
  }
  CHECK(checked == 4);
}
