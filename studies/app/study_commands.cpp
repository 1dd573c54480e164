// The studies' fragsim subcommands, linked into fragsim when studies/ is built.
#include "study_commands.hpp"

#include "calibrate_command.hpp"
#include "precision_command.hpp"
#include "scan_commands.hpp"
#include "series_commands.hpp"

namespace fragkit::sim {

void add_study_commands(CLI::App& app) {
  add_series_commands(app);
  add_precision_command(app);
  add_calibrate_command(app);
  studies::add_scan_commands(app);
}

}  // namespace fragkit::sim
