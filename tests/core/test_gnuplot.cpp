// The shared gnuplot runner: a good script makes its image from the script's folder, a bad
// one fails with an error naming the wanted plot and carrying gnuplot's message.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fragkit/error.hpp"
#include "fragkit/gnuplot.hpp"

namespace fs = std::filesystem;

namespace {
fs::path scratch(const char* name) {
  fs::path d = fs::path(FRAGKIT_TEST_TMP) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("shell_quote survives quotes", "[gnuplot]") {
  CHECK(fragkit::shell_quote("a b") == "'a b'");
  CHECK(fragkit::shell_quote("it's") == "'it'\\''s'");
}

TEST_CASE("run_gnuplot runs in the script's folder and passes definitions", "[gnuplot]") {
  REQUIRE(fragkit::gnuplot_available());  // a build dependency (.ci/packages.txt)
  const fs::path d = scratch("gnuplot_ok");
  std::ofstream(d / "data.dat") << "1 1\n2 4\n3 9\n";
  std::ofstream(d / "p.gp")
      << "set terminal " << fragkit::gnuplot_png_terminal()
      << " size 200,150\nset output outfile\nplot 'data.dat' using 1:2 with lines\n";
  fragkit::run_gnuplot(d / "p.gp", "test", d / "p.png", {"outfile='p.png'"});
  REQUIRE(fs::exists(d / "p.png"));
  CHECK(fs::file_size(d / "p.png") > 100);
  CHECK_FALSE(fs::exists(d / "p.gp.log"));
}

TEST_CASE("run_gnuplot names the plot and gnuplot's complaint on a bad script", "[gnuplot]") {
  REQUIRE(fragkit::gnuplot_available());  // a build dependency (.ci/packages.txt)
  const fs::path d = scratch("gnuplot_bad");
  std::ofstream(d / "bad.gp") << "plot 'no_such_file.dat' using 1:2\n";
  try {
    fragkit::run_gnuplot(d / "bad.gp", "test", d / "wanted.png");
    FAIL("no error");
  } catch (const fragkit::Error& e) {
    const std::string m = e.what();
    CHECK(e.kind() == fragkit::Error::Kind::output);
    CHECK(m.find("wanted.png") != std::string::npos);
    CHECK(m.find("no_such_file.dat") != std::string::npos);
  }
}

TEST_CASE("write_and_run_gnuplot saves a rerunnable script and renames its plots into place",
          "[gnuplot]") {
  REQUIRE(fragkit::gnuplot_available());
  const fs::path d = scratch("gnuplot_atomic");
  auto build = [](const fragkit::PlotTarget& target) {
    const std::string a = target("a.png");  // in this order: the result lists them as called
    const std::string b = target("b.png");
    return "set terminal " + fragkit::gnuplot_png_terminal() + " size 200,150\nset output '" + a +
           "'\nplot x\nset output '" + b + "'\nplot x*x\nset output\n";
  };
  const auto files = fragkit::write_and_run_gnuplot(d, "plots.gp", build, "test");
  REQUIRE(files.size() == 3);
  CHECK(files[0] == d / "plots.gp");
  CHECK(files[1] == d / "a.png");
  CHECK(files[2] == d / "b.png");
  CHECK(fs::file_size(d / "a.png") > 100);
  CHECK(fs::file_size(d / "b.png") > 100);
  std::ifstream f(d / "plots.gp");
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  CHECK(text.find("set output '" + (d / "a.png").string() + "'") !=
        std::string::npos);  // final names
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++entries;
  CHECK(entries == 3);  // no temporaries, no run script, no log
}

TEST_CASE("write_and_run_gnuplot leaves no plot when gnuplot fails", "[gnuplot]") {
  REQUIRE(fragkit::gnuplot_available());
  const fs::path d = scratch("gnuplot_atomic_bad");
  auto build = [](const fragkit::PlotTarget& target) {
    return "set terminal " + fragkit::gnuplot_png_terminal() + "\nset output '" + target("a.png") +
           "'\nplot 'missing.dat'\n";
  };
  try {
    fragkit::write_and_run_gnuplot(d, "plots.gp", build, "test");
    FAIL("no error");
  } catch (const fragkit::Error& e) {
    CHECK(std::string(e.what()).find("a.png") != std::string::npos);
    CHECK(std::string(e.what()).find("missing.dat") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(d / "a.png"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++entries;
  CHECK(entries == 1);  // only the script, kept for inspection
}
