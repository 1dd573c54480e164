// The fragsim subcommands of the studies module (sweep, analyze, precision, calibrate).
// They are linked in when studies/ is built (sim and fit both on); otherwise
// no_study_commands.cpp adds none.
#pragma once

#include <CLI/CLI.hpp>

namespace fragkit::sim {

/// Adds the studies' subcommands to `app` (none when the studies module is not built).
void add_study_commands(CLI::App& app);

}  // namespace fragkit::sim
