// fragsim scan (the virtual flatbed scanner) and fragsim scan-check (the scanner step checked).
#pragma once

#include <CLI/CLI.hpp>

namespace fragkit::studies {

/// Adds the subcommands `scan` and `scan-check` to fragsim.
void add_scan_commands(CLI::App& app);

}  // namespace fragkit::studies
