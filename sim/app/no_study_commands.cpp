// fragsim without the studies module (FRAGKIT_WITH_FIT=OFF): no sweep, analyze, precision
// or calibrate subcommands.
#include "study_commands.hpp"

namespace fragkit::sim {

void add_study_commands(CLI::App&) {}

}  // namespace fragkit::sim
