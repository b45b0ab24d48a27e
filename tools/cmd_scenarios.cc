// Placeholder until its issue lands: registers no subcommand.
#include "tools/commands.h"

namespace autocast::tools {
void add_scenario_commands(CLI::App&) {}
}  // namespace autocast::tools
