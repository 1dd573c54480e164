// The `fragsim precision` subcommand: the work-precision study of one impact.
#pragma once

#include <CLI/CLI.hpp>

namespace fragkit::sim {

/// Adds `precision` (results and errors against run time over the time step, the
/// integrator, the particle count and the number of realizations; tables, report and plot
/// in --out) to `app`. Its callback throws fragkit::Error on bad input; main prints e.what()
/// and exits non-zero.
void add_precision_command(CLI::App& app);

}  // namespace fragkit::sim
