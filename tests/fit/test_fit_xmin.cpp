// The xmin scan: every distinct value is a candidate; the pruned search finds the same
// minimum as the plain one; both agree with R poweRlaw's estimate_xmin on fixed samples.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fragkit/fit/estimators.hpp"
#include "fragkit/fit/generate.hpp"
#include "fragkit/fit/xmin_scan.hpp"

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
