// A sweep on a Slurm cluster: `autocast sweep FILE --slurm --db OUT` writes a job array (one task per
// shard, `sweep --shard I/N` into its own database in the work folder OUT's stem + ".slurm" beside
// OUT, a worker per allocated core) and a merge job that waits for it (afterok) and runs `merge
// --sweep FILE` into OUT. Re-running the command submits only the shards that still miss runs (each
// shard sweep resumes). `autocast sweep-status --db OUT` counts runs per shard.
#pragma once

#include <string>
#include <vector>

namespace CLI { class App; }

namespace autocast::tools {

struct SlurmOptions {
  std::string file;                // sweep TOML
  std::vector<std::string> sets;   // --set lines, for every run
  std::string db;                  // OUT, the merged database
  int jobs = 1;                    // cores (and sweep workers) per task
  int tasks = -1;                  // shards; -1 (not given) = the work folder's, or min(runs, 100)
  std::string partition;           // sbatch --partition ("" = the cluster's default)
  std::string time;                // sbatch --time per task ("" = the partition's default)
  bool dry_run = false;            // print the plan and the scripts; write and submit nothing
  bool allow_mixed_builds = false;  // passed on to the shard sweeps
  std::string estimate_from;        // --dry-run: price the missing runs by this database's wall times
};

// Fails (exit 2, one line) on bad options, a work folder of another sweep, or no reachable Slurm.
void slurm_sweep(const SlurmOptions& o);

void add_sweep_status_command(CLI::App& app);  // sweep-status --db OUT

}  // namespace autocast::tools
