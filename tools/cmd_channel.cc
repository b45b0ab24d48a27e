// Placeholder until its issue lands: registers no subcommand.
#include "tools/commands.h"

namespace autocast::tools {
void add_channel_commands(CLI::App&) {}
}  // namespace autocast::tools
