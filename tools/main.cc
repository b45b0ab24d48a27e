// autocast: the command-line front end. Each subcommand group lives in its own cmd_*.cc.
#include <CLI/CLI.hpp>

#include "tools/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"autocast: cooperative-perception simulator (SUMO + Embree LiDAR + 3GPP V2X + AutoCast scheduling)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", AUTOCAST_VERSION);
  autocast::tools::add_scenario_commands(app);
  autocast::tools::add_lidar_command(app);
  autocast::tools::add_channel_commands(app);
  autocast::tools::add_bench_scheduler_command(app);
  autocast::tools::add_results_commands(app);
  autocast::tools::add_sweep_command(app);
  autocast::tools::add_sweep_status_command(app);
  autocast::tools::add_render_command(app);
  autocast::tools::add_export_command(app);
  autocast::tools::add_validate_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 uses exit code 0 for --help, and RuntimeError(code) for our own command failures.
    const int code = app.exit(e);
    return code == 0 ? 0 : (dynamic_cast<const CLI::RuntimeError*>(&e) ? code : 2);
  }
  return 0;
}
