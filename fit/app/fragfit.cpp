// fragfit: power-law fits of fragment mass distributions (docs/fitting.md).
//   fragfit fit FILE... [--model auto|powerlaw|truncated|cutoff|all] [--xmin auto|VALUE]
//                       [--xmax auto|none|VALUE] [--bootstrap N] [--seed S] [--csv OUT] [--plot
//                       OUT.png]
//   fragfit compare A B ... --out DIR
//   fragfit generate --kind powerlaw --n 5000 --tau 1.9 --out sample.csv
#include <fmt/format.h>
#include <gsl/gsl_errno.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <thread>

#include "fragkit/cli.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fit/commands.hpp"
#include "fragkit/version.hpp"

namespace {

using namespace fragkit;
using namespace fragkit::fit;
namespace cli = fragkit::cli;

// Options shared by fit and compare, kept as strings until validated by the library.
struct CommonArgs {
  std::string model = "auto", xmin = "auto", xmax = "auto";
  std::size_t bootstrap = 0;
  long long gof = -1;
  unsigned long long seed = 1;
  unsigned threads = 2;
  std::size_t min_tail = 50;
  bool exclude_largest = false, continuous = false;
};

// --xmin and --xmax values
bool positive(double v) { return v > 0.0; }

void add_common(CLI::App* app, CommonArgs& a) {
  app->add_option("--model", a.model,
                  "auto (picks by likelihood-ratio tests) or one model; all fits each")
      ->check(cli::one_of({"auto", "powerlaw", "truncated", "cutoff", "all"}));
  app->add_option("--xmin", a.xmin,
                  "auto (KS scan, never below the table's detection limit) or a value of mass/m0")
      ->check(cli::word_or_number({"auto"}, positive, "auto or a value > 0"));
  app->add_option("--xmax", a.xmax,
                  "upper end of the truncated model: auto (largest value), none, or a value")
      ->check(cli::word_or_number({"auto", "none"}, positive, "auto, none or a value > 0"));
  app->add_option("--bootstrap", a.bootstrap,
                  "resamples of the whole procedure for the confidence interval (0 = none)")
      ->check(cli::count());
  app->add_option("--gof", a.gof, "goodness-of-fit resamples (default: the --bootstrap count)")
      ->check(cli::count());
  app->add_option("--seed", a.seed, "seed of all random draws")->check(cli::count());
  app->add_option("--threads", a.threads, "bootstrap threads")
      ->check(cli::count_at_least(1, "a count >= 1"));
  app->add_option("--min-tail", a.min_tail, "minimum points above xmin")->check(cli::count());
  app->add_flag("--exclude-largest", a.exclude_largest, "drop the largest fragment before fitting");
  app->add_flag("--continuous", a.continuous, "use the continuous models even for integer data");
}

FitOptions to_options(const CommonArgs& a) {
  FitOptions o;
  o.model = parse_model_choice(a.model);
  o.xmin = parse_xmin(a.xmin);
  parse_xmax(a.xmax, o);
  o.bootstrap = a.bootstrap;
  if (a.gof >= 0) o.gof = static_cast<std::size_t>(a.gof);
  o.seed = a.seed;
  o.threads = a.threads;
  o.scan.min_tail = a.min_tail;
  o.exclude_largest = a.exclude_largest;
  o.continuous = a.continuous;
  o.validate();
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  gsl_set_error_handler_off();  // every GSL status is checked by the library
  CLI::App app{"fragfit: maximum-likelihood power-law fits of fragment mass distributions"};
  app.set_version_flag("--version", fragkit::version_line("fragfit"));
  app.require_subcommand(1);

  CommonArgs fa;
  std::vector<std::string> fit_files;
  std::string csv, plot;
  bool pool = false;
  auto* fit =
      app.add_subcommand("fit", "fit each fragment table (HDF5, CSV or text) and print a table");
  fit->add_option("files", fit_files, "fragment tables")->required();
  add_common(fit, fa);
  fit->add_option("--csv", csv, "write one row per dataset and model");
  fit->add_option("--plot", plot,
                  "log-log plot of F(m) with the fits (.png or .svg, through gnuplot)");
  fit->add_flag("--pool", pool, "also fit one exponent shared by all tables");
  bool particles = false;
  double kmin_floor = 2;
  fit->add_flag(
      "--particles", particles,
      "fit particle counts k = n_particles of simulation tables (discrete) instead of mass/m0; "
      "--xmin/--xmax are then in particles");
  fit->add_option(
      "--kmin-floor", kmin_floor,
      "with --particles: smallest xmin the scan may pick [particles] (default 2: above the "
      "single-particle debris peak)");

  CommonArgs ca;
  std::vector<std::string> cmp_files;
  std::string out_dir;
  auto* cmp =
      app.add_subcommand("compare", "the identical pipeline on several tables, side by side");
  cmp->add_option("files", cmp_files, "two or more fragment tables")->required();
  add_common(cmp, ca);
  cmp->add_option("--out", out_dir,
                  "folder for compare.md, compare.csv, compare_pairs.csv, compare.png, compare.svg")
      ->required();

  GeneratorSpec g;
  std::string gen_out;
  auto* gen =
      app.add_subcommand("generate", "write a sample with known parameters as a fragment table");
  gen->add_option("--kind", g.kind, "distribution of the sample (default powerlaw)")
      ->check(cli::one_of({"powerlaw", "truncated", "cutoff", "lognormal", "exponential"}));
  gen->add_flag("--discrete", g.discrete, "integer values (powerlaw, truncated, cutoff)");
  gen->add_option("--n", g.n, "number of values")->check(cli::count_at_least(1, "a count >= 1"));
  gen->add_option("--tau", g.tau, "exponent");
  gen->add_option("--xmin", g.xmin, "lower end");
  gen->add_option("--xmax", g.xmax, "upper end (truncated)");
  gen->add_option("--lambda", g.lambda, "cutoff rate (cutoff) or rate (exponential)");
  gen->add_option("--mu", g.mu, "lognormal: mean of ln x");
  gen->add_option("--sigma", g.sigma, "lognormal: standard deviation of ln x");
  gen->add_option("--seed", g.seed, "seed")->check(cli::count());
  gen->add_option("--out", gen_out, "output file: .h5, .csv, or text (one value a line)")
      ->required();

  return cli::run_app(app, argc, argv, "fragfit", [&] {
    if (fit->parsed()) {
      FitCommand c;
      for (auto& f : fit_files) c.files.emplace_back(f);
      c.options = to_options(fa);
      c.csv = csv;
      c.plot = plot;
      c.pool = pool;
      c.particles = particles;
      c.kmin_floor = kmin_floor;
      std::cout << run_fit(c);
    } else if (cmp->parsed()) {
      CompareCommand c;
      for (auto& f : cmp_files) c.files.emplace_back(f);
      c.options = to_options(ca);
      c.out_dir = out_dir;
      std::cout << run_compare(c);
    } else if (gen->parsed()) {
      run_generate(g, gen_out);
      std::cout << "wrote " << gen_out << "\n";
    }
  });
}
