// A stand-in for fragsim with only the series subcommands (sweep, analyze), so the CLI and
// the MPI smoke test run before and independently of the wiring into fragsim.cpp.
#include <cstdio>

#include "series_commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fragsim sweep/analyze (test driver)"};
  app.require_subcommand(1);
  fragkit::sim::add_series_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
