// The `fragsim picture` subcommand: a PNG of a run's final state.
#pragma once

#include <CLI/CLI.hpp>

namespace fragkit::sim {

/// Adds `picture RUN.h5 [--out PIC.png] [--view side|top|both] [--width PX]` to `app`. Its
/// callback throws fragkit::Error on bad input; main prints e.what() and exits non-zero.
void add_picture_command(CLI::App& app);

}  // namespace fragkit::sim
