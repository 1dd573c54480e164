// fragfit benchmark (not a test): cost of the xmin scan + fit and of the bootstrap of the
// whole procedure against n, and how the bootstrap interval settles with resamples.
//   bench_fit scaling   [--max-n N] [--resamples R] [--threads T]   n = 1e3 ... max-n
//   bench_fit precision [--n N] [--threads T]                       CI vs resamples vs seconds
//   bench_fit export    --n N --seed S --out FILE                   one value a line, for the peers
//   bench_fit xmin      [--max-n N] [--max-n-cutoff N] [--plain-n N]  cost of the exhaustive
//                       xmin scan per model and data kind, pruned and (up to plain-n) plain
#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>

#include "fragkit/fit/estimators.hpp"
#include "fragkit/fit/generate.hpp"
#include "fragkit/fit/pipeline.hpp"
#include "fragkit/fit/xmin_scan.hpp"

using namespace fragkit;
using namespace fragkit::fit;

namespace {
double arg(int argc, char** argv, const char* name, double def) {
  for (int i = 2; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return std::atof(argv[i + 1]);
  return def;
}
std::string sarg(int argc, char** argv, const char* name, const char* def) {
  for (int i = 2; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return def;
}
std::vector<double> sample(std::size_t n, std::uint64_t seed) {
  GeneratorSpec g;
  g.n = n;
  g.tau = 1.9;
  g.seed = seed;  // pure power law above 1, tau = 1.9 (tensile exponent)
  return generate(g);
}
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int main(int argc, char** argv) {
  disable_gsl_abort();
  std::string mode = argc > 1 ? argv[1] : "scaling";
  unsigned threads = static_cast<unsigned>(arg(argc, argv, "--threads", 2));
  if (mode == "scaling") {
    double max_n = arg(argc, argv, "--max-n", 1e6);
    std::size_t R = static_cast<std::size_t>(arg(argc, argv, "--resamples", 1000));
    fmt::print(
        "# pure power law tau = 1.9, xmin by KS scan, {} bootstrap resamples of the whole "
        "procedure, {} threads\n",
        R, threads);
    fmt::print(
        "# boot s is wall time; boot cpu s is process CPU time (all threads): on a shared machine "
        "the\n"
        "# wall time on idle cores is about cpu / threads\n");
    fmt::print("{:>9} {:>8} {:>8} {:>9} {:>11} {:>9} {:>11} {:>10} {:>12} {:>20}\n", "n", "tau",
               "Fisher", "boot_err", "xmin", "n_tail", "scan+fit s", "boot s", "boot cpu s",
               "95% CI");
    for (double n = 1e3; n <= max_n * 1.0001; n *= 10) {
      FitOptions o;
      o.model = ModelChoice::powerlaw;
      o.bootstrap = R;
      o.gof = 0;
      o.threads = threads;
      std::vector<double> v = sample(static_cast<std::size_t>(n), 1);
      std::clock_t c0 = std::clock();
      DatasetFit d = fit_dataset(v, "bench", o);
      double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      const ModelFit& f = d.models[0];
      fmt::print(
          "{:>9.0f} {:>8.4f} {:>8.4f} {:>9.4f} {:>11.4g} {:>9} {:>11.4f} {:>10.3f} {:>12.3f} "
          "{:>9.4f} {:>9.4f}\n",
          n, f.tau, f.tau_err_fisher, f.boot_err, f.xmin, f.n_tail, f.seconds, f.boot_seconds, cpu,
          f.ci_low, f.ci_high);
      std::fflush(stdout);
    }
  } else if (mode == "precision") {
    std::size_t n = static_cast<std::size_t>(arg(argc, argv, "--n", 1e4));
    std::vector<double> v = sample(n, 1);
    fmt::print("# work-precision: n = {}, pure power law tau = 1.9, xmin by KS scan, {} threads\n",
               n, threads);
    fmt::print(
        "# the interval and the bootstrap error settle as resamples grow; seconds grow linearly\n");
    fmt::print("{:>10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "resamples", "ci_low", "ci_high",
               "width", "boot_err", "Fisher", "seconds");
    for (std::size_t R : {10, 30, 100, 300, 1000, 3000}) {
      FitOptions o;
      o.model = ModelChoice::powerlaw;
      o.bootstrap = R;
      o.gof = 0;
      o.threads = threads;
      o.seed = 7;
      DatasetFit d = fit_dataset(v, "bench", o);
      const ModelFit& f = d.models[0];
      fmt::print("{:>10} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.3f}\n", R, f.ci_low,
                 f.ci_high, f.ci_high - f.ci_low, f.boot_err, f.tau_err_fisher, f.boot_seconds);
      std::fflush(stdout);
    }
  } else if (mode == "xmin") {
    const double max_n = arg(argc, argv, "--max-n", 1e6);
    const double max_cut = arg(argc, argv, "--max-n-cutoff", 1e5);
    const double plain_n = arg(argc, argv, "--plain-n", 1e4);
    fmt::print(
        "# exhaustive xmin scan (every distinct value with >= 50 points above it), one thread;\n"
        "# sample: n/2 lognormal(0, 1) body + n/2 power law tau = 1.9 above 1 (discrete: k = "
        "ceil(3 x))\n");
    fmt::print("{:>9} {:>10} {:>10} {:>9} {:>11} {:>9} {:>11} {:>11}\n", "n", "kind", "model",
               "distinct", "candidates", "xmin", "pruned s", "plain s");
    for (double n = 1e3; n <= max_n * 1.0001; n *= 10) {
      for (bool discrete : {false, true}) {
        GeneratorSpec g;
        g.n = static_cast<std::size_t>(n / 2);
        g.tau = 1.9;
        g.seed = 3;
        std::vector<double> v = generate(g);
        g.kind = "lognormal";
        g.seed = 4;
        for (double x : generate(g)) v.push_back(x);
        if (discrete)
          for (double& x : v) x = std::ceil(3 * x);
        Sample s = make_sample(v);
        for (Model m : {Model::powerlaw, Model::truncated, Model::cutoff}) {
          if (m == Model::cutoff && n > max_cut * 1.0001) continue;
          ScanOptions o;
          double t0 = now();
          ScanResult r = scan_xmin(s, m, o);
          double tp = now() - t0, tq = NAN;
          if (n <= plain_n * 1.0001) {
            o.prune = false;
            t0 = now();
            ScanResult q = scan_xmin(s, m, o);
            tq = now() - t0;
            if (q.xmin != r.xmin) fmt::print("# MISMATCH plain xmin {}\n", q.xmin);
          }
          fmt::print("{:>9.0f} {:>10} {:>10} {:>9} {:>11} {:>9.4g} {:>11.4f} {:>11.4f}\n", n,
                     discrete ? "discrete" : "continuous", to_string(m), s.distinct(), r.candidates,
                     r.xmin, tp, tq);
          std::fflush(stdout);
        }
      }
    }
  } else if (mode == "export") {
    std::size_t n = static_cast<std::size_t>(arg(argc, argv, "--n", 5000));
    std::string out = sarg(argc, argv, "--out", "bench_sample.txt");
    std::ofstream f(out);
    for (double x : sample(n, static_cast<std::uint64_t>(arg(argc, argv, "--seed", 1))))
      f << fmt::format("{:.17g}\n", x);
    double t0 = now();
    FitOptions o;
    o.model = ModelChoice::powerlaw;
    DatasetFit d = fit_dataset(sample(n, static_cast<std::uint64_t>(arg(argc, argv, "--seed", 1))),
                               "bench", o);
    fmt::print(
        "fragfit: n = {} tau = {:.6f} xmin = {:.6g} ks = {:.6f} n_tail = {} seconds = {:.4f}\n", n,
        d.models[0].tau, d.models[0].xmin, d.models[0].ks, d.models[0].n_tail, now() - t0);
  } else {
    fmt::print(stderr,
               "bench_fit: unknown mode '{}' (expected scaling, precision, xmin or export)\n",
               mode);
    return 2;
  }
  return 0;
}
