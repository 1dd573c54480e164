// The `fragsim calibrate` subcommand: a virtual uniaxial test giving the macroscopic E, nu
// and strength of a scene's micro-parameters (docs/model.md §8).
#pragma once

#include <CLI/CLI.hpp>

namespace fragkit::sim {

/// Adds `calibrate [SCENE.toml] [--set key=value]... [--mode tension|compression]
/// [--strain-rate R] [--max-strain X] [--out DIR]` to `app`: writes DIR/calibration.csv
/// (stress-strain curve), DIR/calibration.md (summary, also printed) and, when gnuplot is
/// there, DIR/calibration.png. Its callback throws fragkit::Error on bad input; main prints
/// e.what() and exits non-zero.
void add_calibrate_command(CLI::App& app);

}  // namespace fragkit::sim
