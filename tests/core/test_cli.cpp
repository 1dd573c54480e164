// The programs' shared command line: validators name the option and the value as typed,
// run_app ends main with 0 (done), 1 (the work failed) or 2 (usage).
#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "fragkit/cli.hpp"
#include "fragkit/error.hpp"

namespace cli = fragkit::cli;

namespace {

// What `v` says of `typed`: "" when accepted.
std::string says(const CLI::Validator& v, std::string typed) { return v(typed); }

// run_app on "prog ARGS..." with a --mode option and a --count option.
int run(std::vector<std::string> args, const std::function<void()>& body = {}) {
  CLI::App app{"prog"};
  std::string mode = "a";
  std::size_t count = 0;
  app.add_option("--mode", mode)->check(cli::one_of({"a", "b"}));
  app.add_option("--count", count)->check(cli::count());
  args.insert(args.begin(), "prog");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return cli::run_app(app, static_cast<int>(argv.size()), argv.data(), "prog", body);
}

}  // namespace

TEST_CASE("CLI validators: refusals give the rule and the value as typed", "[cli][errors]") {
  CHECK(says(cli::count(), "3").empty());
  CHECK(says(cli::count(), "-3") == "a count >= 0, not -3");  // not 2^64 - 3
  CHECK(says(cli::count(), "2.5") == "a count >= 0, not 2.5");
  CHECK(says(cli::count(), "many") == "a count >= 0, not many");
  CHECK(says(cli::count_at_least(1, "a count >= 1"), "0") == "a count >= 1, not 0");
  CHECK(says(cli::greater_than(0, "a resolution > 0 dpi"), "-600") ==
        "a resolution > 0 dpi, not -600");
  CHECK(says(cli::greater_than(0, "a mass > 0 kg"), "1e-3").empty());
  CHECK(says(cli::greater_than(0, "a mass > 0 kg"), "nan") == "a mass > 0 kg, not nan");
  CHECK(says(cli::at_least(0, "a thickness >= 0 m"), "0").empty());
  CHECK(says(cli::in_range(64, 20000, "a width in [64, 20000] px"), "20001") ==
        "a width in [64, 20000] px, not 20001");
  CHECK(says(cli::in_range(64, 20000, "a width in [64, 20000] px"), "64").empty());
  CHECK(says(cli::one_of({"side", "top"}), "front") == "front not in {side,top}");
  CHECK(says(cli::one_of({"side", "top"}), "top").empty());
}

TEST_CASE("CLI run_app: exit status 0 done, 1 the work failed, 2 usage", "[cli][errors]") {
  bool ran = false;
  CHECK(run({"--mode", "b"}, [&] { ran = true; }) == cli::kExitOk);
  CHECK(ran);
  ran = false;
  CHECK(run({"--mode", "c"}, [&] { ran = true; }) == cli::kExitUsage);  // refused by CLI11
  CHECK(run({"--count", "-3"}, [&] { ran = true; }) == cli::kExitUsage);
  CHECK(run({"--colour", "red"}, [&] { ran = true; }) == cli::kExitUsage);  // unknown option
  CHECK_FALSE(ran);                                                         // no work
  CHECK(run({}, [] { throw fragkit::Error::parameter("prog", "--x", "1", "x > 1"); }) ==
        cli::kExitUsage);
  CHECK(run({}, [] { throw fragkit::Error::output("prog --out", "/sys/x", "no"); }) ==
        cli::kExitFailure);
  CHECK(run({}, [] { throw fragkit::Error::missing_file("prog", "x.h5", "run file"); }) ==
        cli::kExitFailure);
  CHECK(run({}, [] { throw std::runtime_error("std::bad_alloc"); }) == cli::kExitFailure);
  CHECK(run({"--help"}) == cli::kExitOk);
}
