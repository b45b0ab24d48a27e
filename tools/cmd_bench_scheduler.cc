// Placeholder until its issue lands: registers no subcommand.
#include "tools/commands.h"

namespace autocast::tools {
void add_bench_scheduler_command(CLI::App&) {}
}  // namespace autocast::tools
