// One registration function per `autocast` subcommand; each lives in its own tools/cmd_*.cc.
// A command's callback returns the process exit code via CLI::RuntimeError (0 ok, 1 failure,
// 2 bad input), so errors print one line and exit with the right code.
#pragma once

namespace CLI { class App; }

namespace autocast::tools {

void add_scenario_commands(CLI::App& app);   // scenarios, run, runs          (issue 2)
void add_lidar_command(CLI::App& app);       // lidar                         (issue 3)
void add_channel_commands(CLI::App& app);    // channel pathloss, channel-study (issue 4)
void add_bench_scheduler_command(CLI::App& app);  // bench-scheduler          (issue 5)
void add_results_commands(CLI::App& app);    // runs, report, regress, merge  (issues 2, 7)
void add_sweep_command(CLI::App& app);       // sweep, sweep --slurm          (issues 7, 16)
void add_sweep_status_command(CLI::App& app);  // sweep-status                (issue 16)
void add_render_command(CLI::App& app);      // render                        (issue 7)
void add_export_command(CLI::App& app);      // export --geojson              (issue 14)
void add_validate_command(CLI::App& app);    // validate [--quick]            (issue 28)

}  // namespace autocast::tools
