// fragfit's subcommands through their library entry points, on generated tables.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "fragkit/error.hpp"
#include "fragkit/fit/commands.hpp"
#include "fragkit/fragment_table.hpp"

using namespace fragkit;
using namespace fragkit::fit;
namespace fs = std::filesystem;

namespace {
struct GslOff {
  GslOff() { disable_gsl_abort(); }
} gsl_off;
fs::path tmp(const std::string& name) {
  fs::path d = fs::path(FRAGKIT_TEST_TMP) / "fit";
  fs::create_directories(d);
  return d / name;
}
std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("fragfit generate + fit: CSV has the documented columns, one row per model",
          "[fit][cli]") {
  GeneratorSpec g;
  g.n = 1500;
  g.tau = 1.9;
  g.seed = 2;
  run_generate(g, tmp("pl19.h5"));
  g.kind = "truncated";
  g.tau = 1.0;
  g.xmax = 1e4;
  run_generate(g, tmp("tr10.csv"));
  g.kind = "powerlaw";
  g.tau = 2.2;
  run_generate(g, tmp("pl22.txt"));
  FitCommand c;
  c.files = {tmp("pl19.h5"), tmp("tr10.csv"), tmp("pl22.txt")};
  c.csv = tmp("fit.csv");
  c.pool = true;
  std::vector<DatasetFit> fits;
  std::string out = run_fit(c, &fits);
  CHECK_THAT(out, Catch::Contains("pl19: n = 1500"));
  CHECK_THAT(out, Catch::Contains("pooled powerlaw"));
  REQUIRE(fits.size() == 3);
  CHECK(fits[1].chosen_fit()->model == Model::truncated);
  std::string csv = slurp(tmp("fit.csv"));
  CHECK(csv.rfind(
            "dataset,model,tau,tau_err,ci_low,ci_high,xmin,xmax,n_tail,ks,p_value,seconds,chosen,",
            0) == 0);
  std::size_t lines = 0, chosen = 0;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    ++lines;
    if (line.rfind("\"tr10\",truncated,", 0) == 0) CHECK(line.find(",1,") != std::string::npos);
  }
  CHECK(lines == 1 + 3 * 4);  // header + (3 models + binned) per dataset
  for (const auto& d : fits) chosen += d.chosen >= 0;
  CHECK(chosen == 3);
}

TEST_CASE("fragfit compare: markdown, CSV, pairwise z-test and plots", "[fit][cli]") {
  GeneratorSpec g;
  g.n = 1500;
  g.tau = 1.9;
  g.seed = 3;
  run_generate(g, tmp("a.csv"));
  g.seed = 4;
  run_generate(g, tmp("b.csv"));
  g.tau = 2.6;
  g.seed = 5;
  run_generate(g, tmp("c.csv"));
  CompareCommand c;
  c.files = {tmp("a.csv"), tmp("b.csv"), tmp("c.csv")};
  c.out_dir = tmp("cmp");
  c.options.model = ModelChoice::powerlaw;
  std::vector<DatasetFit> fits;
  run_compare(c, &fits);
  REQUIRE(fits.size() == 3);
  ExponentDifference same = exponent_difference(fits[0], fits[1]);
  ExponentDifference differ = exponent_difference(fits[0], fits[2]);
  CHECK(same.p > 0.01);
  CHECK(differ.p < 1e-6);
  CHECK_THAT(slurp(c.out_dir / "compare.md"), Catch::Contains("| a | c |"));
  CHECK(slurp(c.out_dir / "compare.csv").rfind("dataset,n,model,tau,tau_err", 0) == 0);
  CHECK(fs::exists(c.out_dir / "compare_pairs.csv"));
  CHECK(fs::exists(c.out_dir / "compare.png.gp"));
  if (std::system("gnuplot --version > /dev/null 2>&1") == 0) {
    CHECK(fs::file_size(c.out_dir / "compare.png") > 1000);
    CHECK(fs::file_size(c.out_dir / "compare.svg") > 1000);
  }
}

TEST_CASE("fragfit: bad inputs are errors naming the file or option", "[fit][cli][errors]") {
  FitCommand c;
  c.files = {tmp("does-not-exist.csv")};
  CHECK_THROWS_WITH(run_fit(c), Catch::Contains("does-not-exist.csv"));
  CompareCommand one;
  one.files = {tmp("a.csv")};
  one.out_dir = tmp("x");
  CHECK_THROWS_WITH(run_compare(one), Catch::Contains("at least two tables"));
  FitCommand p;
  GeneratorSpec g;
  g.n = 100;
  run_generate(g, tmp("small.csv"));
  p.files = {tmp("small.csv")};
  p.plot = tmp("plot.jpg");
  CHECK_THROWS_WITH(run_fit(p), Catch::Contains(".png or .svg"));
}

TEST_CASE(
    "fragfit fit --particles: k = n_particles of a simulation table, floored above the debris peak",
    "[fit][cli]") {
  // A discrete power law k >= 1 (tau = 1.9) plus 3000 extra single particles (the simulations'
  // debris peak); masses are deliberately unrelated to k, so only the k column can give tau.
  GeneratorSpec g;
  g.discrete = true;
  g.n = 3000;
  g.tau = 1.9;
  g.xmin = 1;
  g.seed = 11;
  std::vector<double> k = generate(g);
  k.insert(k.end(), 3000, 1.0);
  FragmentTable t;
  t.m0 = 1e-3;
  t.detection_limit = 1e-6;
  t.source = Source::simulation;
  for (std::size_t i = 0; i < k.size(); ++i) {
    t.sample.push_back(0);
    t.mass.push_back(1e-6 * static_cast<double>(1 + i % 7));
    t.mass_rel.push_back(t.mass.back() / t.m0);
    t.n_particles.push_back(static_cast<std::int64_t>(k[i]));
  }
  write_table_hdf5(t, tmp("sim_k.h5"));
  FitCommand c;
  c.files = {tmp("sim_k.h5")};
  c.particles = true;
  c.options.model = ModelChoice::truncated;
  std::vector<DatasetFit> fits;
  run_fit(c, &fits);
  REQUIRE(fits.size() == 1);
  CHECK(fits[0].discrete);
  const ModelFit* f = fits[0].chosen_fit();
  REQUIRE(f != nullptr);
  CHECK(f->xmin >= 2);
  CHECK(std::abs(f->tau - 1.9) < 3 * f->tau_err + 0.02);
  c.kmin_floor = 5;  // the scan alone picks k = 2 here: the floor must hold it at 5
  run_fit(c, &fits);
  REQUIRE(fits[0].chosen_fit() != nullptr);
  CHECK(fits[0].chosen_fit()->xmin >= 5);
  CHECK(std::abs(fits[0].chosen_fit()->tau - 1.9) < 3 * fits[0].chosen_fit()->tau_err + 0.02);
  c.kmin_floor = 2;
  // a table without particle counts is refused, naming it
  g.discrete = false;
  run_generate(g, tmp("no_k.h5"));
  c.files = {tmp("no_k.h5")};
  CHECK_THROWS_WITH(run_fit(c), Catch::Contains("no_k.h5") && Catch::Contains("n_particles"));
  c.files = {tmp("sim_k.h5")};
  c.kmin_floor = 0.5;
  CHECK_THROWS_WITH(run_fit(c), Catch::Contains("kmin_floor"));
}

TEST_CASE("fragfit: a bad output path is refused before any table is read, naming the option",
          "[fit][cli][errors]") {
  // The input does not exist: an error about the output proves it came first.
  const fs::path dir = tmp("bad_out");
  fs::remove_all(dir);
  fs::create_directories(dir / "folder");
  std::ofstream(dir / "file.txt") << "x";
  FitCommand c;
  c.files = {tmp("never-read.csv")};
  c.csv = dir / "folder";
  CHECK_THROWS_WITH(run_fit(c), Catch::StartsWith("fit --csv: cannot write '") &&
                                    Catch::Contains("folder': it is a folder"));
  c.csv = dir / "file.txt" / "sub" / "fit.csv";
  CHECK_THROWS_WITH(
      run_fit(c), Catch::StartsWith("fit --csv: ") && Catch::Contains("file.txt' is not a folder"));
  // a folder no file can be created in (as root, for whom modes do not count: /sys)
  const fs::path ro = fs::is_directory("/sys") ? fs::path("/sys") : dir;
  c.csv = ro / "fit.csv";
  if (ro == "/sys")
    CHECK_THROWS_WITH(run_fit(c),
                      Catch::StartsWith("fit --csv: ") &&
                          Catch::Contains("no file can be created in the folder '/sys'"));
  c.csv.clear();
  c.plot = ro / "sub" / "fit.png";
  if (ro == "/sys")
    CHECK_THROWS_WITH(run_fit(c), Catch::StartsWith("fit --plot: ") &&
                                      Catch::Contains("'/sys/sub' cannot be created in '/sys'"));
  c.plot = dir / "fit.jpg";
  CHECK_THROWS_WITH(run_fit(c),
                    Catch::StartsWith("fit --plot: ") && Catch::Contains(".png or .svg"));
  CompareCommand cmp;
  cmp.files = {tmp("never-read-a.csv"), tmp("never-read-b.csv")};
  cmp.out_dir = dir / "file.txt";
  CHECK_THROWS_WITH(run_compare(cmp), Catch::StartsWith("compare --out: ") &&
                                          Catch::Contains("it exists and is not a folder"));
  GeneratorSpec g;
  CHECK_THROWS_WITH(run_generate(g, dir / "folder"),
                    Catch::StartsWith("generate --out: ") && Catch::Contains("it is a folder"));
  // nothing was left behind by the checks, and a folder that can be created is accepted
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 2);
  g.n = 100;
  run_generate(g, dir / "new" / "s.csv");
  CHECK(fs::exists(dir / "new" / "s.csv"));
}
