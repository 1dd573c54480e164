// The `fragsim sweep` and `fragsim analyze` subcommands (impact series).
#pragma once

#include <CLI/CLI.hpp>

namespace fragkit::sim {

/// Adds `sweep` (velocities x realizations of a scene, on threads or under mpirun, into a
/// sweep file) and `analyze` (CSV tables and gnuplot plots from a sweep file) to `app`.
/// Their callbacks throw fragkit::Error on bad input; main prints e.what() and exits non-zero.
void add_series_commands(CLI::App& app);

}  // namespace fragkit::sim
