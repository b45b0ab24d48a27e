// `autocast sweep FILE`: runs every configuration of a sweep file in worker processes (libsumo allows
// one simulation per process, so never threads), each run stored in its own transaction. Resumable:
// run ids already stored with status ok are skipped, so a killed sweep loses and duplicates nothing.
// Ctrl-C stops dispatching; workers finish the run in hand and the sweep exits cleanly. A database
// holding runs of another build is refused (exit 2) unless --allow-mixed-builds.
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include <CLI/CLI.hpp>

#include "results/store.h"
#include "scenarios/scenario.h"
#include "scenarios/sweep.h"
#include "sim/core/build_info.h"
#include "sim/run.h"
#include "tools/cli_util.h"
#include "tools/commands.h"
#include "tools/slurm.h"
#include "tools/supervise.h"
#include "tools/sweep_plan.h"

namespace autocast::tools {
namespace {

volatile sig_atomic_t g_interrupted = 0;
void on_sigint(int) { g_interrupted = 1; }

struct SweepArgs {
  std::string file;
  int jobs = 1;
  std::string db = "sweep.sqlite";
  std::vector<std::string> sets;
  std::string shard;
  bool quiet = false;
  bool allow_mixed_builds = false;
  bool keep_failed = false;  // resume: leave runs stored as failed as they are
  bool dry_run = false;
  std::string estimate_from;  // --dry-run: price the runs by this database's wall times
  bool slurm = false;
  SlurmOptions slurm_opts;  // --tasks, --partition, --time (the rest is copied from above)
  // --repeat / --seed-offset: override the sweep file's repeat (and offset 0) when given.
  int repeat = 1;
  long long seed_offset = 0;
  bool repeat_given = false, seed_offset_given = false;
};

// Runs one configuration and stores it; a run that fails is stored as failed with its error.
// Returns 0 for ok, 1 for a failed run, 2 if even the store write failed.
// threads: the worker's share of the cores (max(1, cores / jobs)), unless the run sets its own.
Expected<scenarios::Scenario> load_run(const scenarios::SweepRun& r, int threads) {
  std::vector<std::string> assignments = r.assignments;
  assignments.insert(assignments.begin(), "threads=" + std::to_string(threads));  // a later threads= wins
  return scenarios::load_scenario(r.scenario, assignments);
}

int run_one(const scenarios::SweepRun& r, results::Store& store, int threads, sim::RunProgress& progress) {
  auto sc = load_run(r, threads);
  if (!sc) {  // validated before dispatch: its files changed or vanished underneath
    std::fprintf(stderr, "autocast sweep: %s\n", sc.error().message.c_str());
    return 2;
  }
  auto out = sim::run_scenario(*sc, nullptr, &progress);
  Status written = ok_status();
  if (out) {
    written = store.write_run(out->record, out->result, out->series, out->schedules, out->deliveries, sim::run_extras(*sc, *out));
  } else {
    written = store.write_run(failed_record(*sc, out.error().message), std::nullopt);
  }
  if (!written) {
    // The transaction rolled back: the database keeps what it had. Say why (disk full, read-only, ...).
    std::fprintf(stderr, "autocast sweep: run %s not stored: %s\n", sim::run_id(*sc).c_str(), written.error().message.c_str());
    return 2;
  }
  return out ? 0 : 1;
}

struct Worker {
  SharedProgress progress;  // how far the run in hand got (read when the worker dies)
  pid_t pid = -1;
  int to_worker = -1;    // parent writes run positions
  int from_worker = -1;  // worker writes (position, code)
  std::optional<std::size_t> busy;  // position of the run in hand
};

// Worker body: read a position, run it, report; exit on EOF.
[[noreturn]] void worker_main(int in_fd, int out_fd, const std::vector<scenarios::SweepRun>& runs, const std::string& db,
                              int threads, const SharedProgress& progress) {
  signal(SIGINT, SIG_IGN);  // the parent decides when to stop; the run in hand finishes
  {
    auto store = results::Store::open(db);
    std::uint32_t pos = 0;
    while (read(in_fd, &pos, sizeof pos) == static_cast<ssize_t>(sizeof pos)) {
      progress.reset();
      std::int32_t msg[2] = {static_cast<std::int32_t>(pos), store ? run_one(runs[pos], *store, threads, progress.get()) : 2};
      if (write(out_fd, msg, sizeof msg) != static_cast<ssize_t>(sizeof msg)) break;
    }
  }  // closed before _exit (which skips destructors), so the connection ends cleanly
  _exit(0);
}

Worker spawn(const std::vector<scenarios::SweepRun>& runs, const std::string& db, int threads) {
  SharedProgress progress;
  int down[2], up[2];
  if (pipe(down) != 0 || pipe(up) != 0) fail(Error{std::string("sweep: pipe: ") + std::strerror(errno)}, 1);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) fail(Error{std::string("sweep: fork: ") + std::strerror(errno)}, 1);
  if (pid == 0) {
    close(down[1]);
    close(up[0]);
    worker_main(down[0], up[1], runs, db, threads, progress);
  }
  close(down[0]);
  close(up[1]);
  return Worker{std::move(progress), pid, down[1], up[0], std::nullopt};
}

// A run's configuration apart from its inputs' contents: two rows with the same key and different run
// ids ran the same parameters on other files. A --sumocfg run's name is compared by file name (older
// stores named it without its folder).
std::string configuration_key(const std::string& scenario, const std::string& mode, const std::string& params_json) {
  std::string name = scenario;
  if (name.starts_with("sumocfg:")) name = "sumocfg:" + std::filesystem::path(name.substr(8)).filename().string();
  return name + "\n" + mode + "\n" + params_json;
}

// A worker died with the run in hand: store the run as failed with the reason (the signal and how far
// it got), so the runs table says what happened and a resume retries it.
Status store_crash(const scenarios::SweepRun& r, int status, const SharedProgress& progress, const std::string& db, int threads) {
  AC_ASSIGN_OR_RETURN(const scenarios::Scenario sc, load_run(r, threads));
  const std::string why = WIFSIGNALED(status) ? crash_reason(WTERMSIG(status), progress.get(), sc)
                                              : "the worker process exited with status " + std::to_string(WEXITSTATUS(status)) +
                                                    " during the run";
  std::fprintf(stderr, "\nsweep: %s; stored as failed, continuing\n", why.c_str());
  AC_ASSIGN_OR_RETURN(results::Store store, results::Store::open(db, results::Store::Mode::kExisting));
  return store.write_run(failed_record(sc, why), std::nullopt);
}

std::string format_eta(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return buf;
}

void sweep_command(const SweepArgs& a) {
  auto spec = scenarios::load_sweep(a.file);
  if (!spec) fail(spec.error());
  if (a.repeat_given) spec->repeat = a.repeat;
  if (a.seed_offset_given) spec->seed_offset = a.seed_offset;
  if (auto st = scenarios::check_repetitions(spec->repeat, spec->seed_offset); !st) fail("sweep", st.error());
  auto all = scenarios::expand_sweep(*spec, a.sets);
  if (!all) fail(all.error());
  std::vector<scenarios::SweepRun> runs = *all;
  if (!a.shard.empty()) {
    int i = 0, n = 1;
    if (auto st = scenarios::parse_shard(a.shard, i, n); !st) fail(st.error());
    runs = scenarios::shard(runs, i, n);
  }
  if (a.jobs < 1 || a.jobs > 256) fail(Error{"--jobs = " + std::to_string(a.jobs) + ": expected 1..256"});

  // Each run's id (parameters + the content of every input file). Two entries that are one run (the
  // same files in two folders, say) run once, so the count announced is the count stored.
  std::vector<std::string> ids;
  std::vector<std::string> config_keys;  // scenario, mode and parameters: the same configuration
  {
    std::map<std::string, std::size_t> first;
    std::vector<scenarios::SweepRun> unique;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      auto sc = scenarios::load_scenario(runs[k].scenario, runs[k].assignments);
      if (!sc) fail(sc.error());
      const std::string id = sim::run_id(*sc);
      if (const auto it = first.find(id); it != first.end()) {
        std::fprintf(stderr, "sweep: run %zu (%s) is run %zu again (same parameters and input contents): it runs once\n", k,
                     runs[k].scenario.c_str(), it->second);
        continue;
      }
      first.emplace(id, k);
      ids.push_back(id);
      config_keys.push_back(configuration_key(sc->name, sc->config.mode, sc->params.to_json()));
      unique.push_back(runs[k]);
    }
    runs = std::move(unique);
  }

  // Resume: skip runs already stored as ok (and, with --keep-failed, as failed). A dry run only
  // reads a database that exists.
  std::vector<std::size_t> todo;
  std::size_t inputs_changed = 0, retried = 0;
  std::error_code ec;
  if (a.dry_run && !std::filesystem::exists(a.db, ec)) {
    for (std::size_t k = 0; k < runs.size(); ++k) todo.push_back(k);
  } else {
    auto store =
        results::Store::open(a.db, a.dry_run ? results::Store::Mode::kReadOnly : results::Store::Mode::kCreate);
    if (!store) fail(store.error());
    if (!a.allow_mixed_builds)
      if (auto st = check_builds(*store, a.db); !st) fail("sweep", st.error());
    auto stored = store->list_runs();
    if (!stored) fail(stored.error(), 1);
    std::map<std::string, results::RunStatus> status_of;
    std::set<std::string> stored_configs;
    for (const auto& r : *stored) {
      status_of.emplace(r.run_id, r.status);
      stored_configs.insert(configuration_key(r.scenario, r.mode, r.params_json));
    }
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto it = status_of.find(ids[k]);
      if (it == status_of.end()) {
        if (stored_configs.contains(config_keys[k])) ++inputs_changed;
        todo.push_back(k);
      } else if (it->second == results::RunStatus::kFailed && !a.keep_failed) {
        ++retried;
        todo.push_back(k);
      }
    }
  }  // closed before forking: each worker opens its own connection
  if (inputs_changed)
    std::fprintf(stderr,
                 "sweep: %zu configurations are stored with other input files (their contents changed since, or the rows "
                 "predate input digests): they run again under new run ids; the old rows stay\n",
                 inputs_changed);
  if (retried) std::fprintf(stderr, "sweep: %zu runs stored as failed run again (--keep-failed leaves them)\n", retried);
  const std::size_t skipped = runs.size() - todo.size();
  // The workers that will run: no more than the runs to run (the loop below starts as many).
  const int banner_workers = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(a.jobs), todo.size()));
  std::fprintf(stderr, "sweep %s: %zu runs, %zu already stored, %zu to run with %d worker%s -> %s\n", spec->name.c_str(),
               runs.size(), skipped, todo.size(), banner_workers, banner_workers == 1 ? "" : "s", a.db.c_str());
  if (a.dry_run) {
    if (a.estimate_from.empty()) return;
    const auto est = estimate_cost(runs, todo, a.estimate_from);
    if (!est) fail(est.error());
    std::fprintf(stderr, "%s\n",
                 cost_line(*est, banner_workers, banner_workers == 1 ? "worker" : "workers", a.estimate_from).c_str());
    return;
  }

  struct sigaction sa {};
  sa.sa_handler = on_sigint;
  sigaction(SIGINT, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  std::deque<std::size_t> queue(todo.begin(), todo.end());
  std::vector<Worker> workers;
  const int jobs = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(a.jobs), std::max<std::size_t>(1, todo.size())));
  // Each worker runs its per-vehicle stages on its share of the cores, so workers x threads never
  // oversubscribes the machine (threads changes no result).
  const int threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / jobs);
  for (int w = 0; w < jobs && !todo.empty(); ++w) workers.push_back(spawn(runs, a.db, threads));
  auto dispatch = [&](Worker& w) {
    if (g_interrupted || queue.empty()) {
      if (w.to_worker >= 0) close(w.to_worker);
      w.to_worker = -1;
      return;
    }
    const std::uint32_t pos = static_cast<std::uint32_t>(queue.front());
    queue.pop_front();
    if (write(w.to_worker, &pos, sizeof pos) == static_cast<ssize_t>(sizeof pos)) w.busy = pos;
  };
  for (auto& w : workers) dispatch(w);

  const auto t0 = std::chrono::steady_clock::now();
  std::size_t done = 0, failed = 0, unstored = 0;
  const bool tty = isatty(STDERR_FILENO);
  std::size_t last_line = 0;
  auto progress = [&](bool final) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = done ? el / static_cast<double>(done) * static_cast<double>(todo.size() - done) : NAN;
    const int width = 30;
    const int filled = todo.empty() ? width : static_cast<int>(width * done / todo.size());
    if (tty) {
      std::fprintf(stderr, "\r[%s%s] %zu/%zu done, %zu failed, ETA %s   ", std::string(filled, '#').c_str(),
                   std::string(width - filled, ' ').c_str(), done, todo.size(), failed, format_eta(eta).c_str());
      if (final) std::fprintf(stderr, "\n");
    } else if (final || done >= last_line + std::max<std::size_t>(1, todo.size() / 10)) {
      last_line = done;
      std::fprintf(stderr, "%zu/%zu done, %zu failed, ETA %s\n", done, todo.size(), failed, format_eta(eta).c_str());
    }
  };

  while (true) {
    std::vector<pollfd> fds;
    std::vector<std::size_t> which;
    for (std::size_t k = 0; k < workers.size(); ++k)
      if (workers[k].from_worker >= 0) {
        fds.push_back({workers[k].from_worker, POLLIN, 0});
        which.push_back(k);
      }
    if (fds.empty()) break;
    const int n = poll(fds.data(), fds.size(), 500);
    if (n < 0 && errno == EINTR) {
      for (auto& w : workers)
        if (!w.busy) dispatch(w);
      continue;
    }
    for (std::size_t f = 0; f < fds.size(); ++f) {
      if (!(fds[f].revents & (POLLIN | POLLHUP))) continue;
      Worker& w = workers[which[f]];
      std::int32_t msg[2];
      if (read(w.from_worker, msg, sizeof msg) == static_cast<ssize_t>(sizeof msg)) {
        ++done;
        if (msg[1] == 1) ++failed;
        if (msg[1] == 2 && !unstored++) queue.clear();  // the store refuses writes: stop dispatching
        w.busy.reset();
        dispatch(w);
        progress(false);
        continue;
      }
      // EOF: the worker exited (queue drained) or crashed with a run in hand.
      close(w.from_worker);
      w.from_worker = -1;
      int status = 0;
      waitpid(w.pid, &status, 0);
      if (w.busy) {
        ++done;
        ++failed;
        if (auto st = store_crash(runs[*w.busy], status, w.progress, a.db, threads); !st) {
          std::fprintf(stderr, "\nautocast sweep: run %s not stored: %s\n", ids[*w.busy].c_str(), st.error().message.c_str());
          if (!unstored++) queue.clear();
        }
        w.busy.reset();
        if (!g_interrupted && !queue.empty()) {
          if (w.to_worker >= 0) close(w.to_worker);
          w = spawn(runs, a.db, threads);
          dispatch(w);
        }
      }
    }
  }
  progress(true);
  // Every worker has exited: fold the write-ahead log into the database file, so the file alone holds
  // every run (a copy without its -wal would lose them) and readers need no WAL recovery.
  if (!unstored) {
    auto store = results::Store::open(a.db, results::Store::Mode::kExisting);
    if (store)
      if (auto st = store->checkpoint(); !st) std::fprintf(stderr, "sweep: %s\n", st.error().message.c_str());
  }
  if (g_interrupted) {
    std::fprintf(stderr, "sweep: interrupted; %zu runs stored, re-run the same command to resume\n", done);
    throw CLI::RuntimeError(130);
  }
  if (unstored)
    fail("sweep", a.db + ": " + std::to_string(unstored) + (unstored == 1 ? " run" : " runs") +
                      " could not be stored (see above); every run stored before is intact; re-run to resume", 1);
  // As make and GNU parallel do: a sweep with a failed run fails.
  if (failed)
    fail("sweep", std::to_string(failed) + (failed == 1 ? " run" : " runs") + " failed; `autocast runs --db " + a.db +
                      " --failed` lists them with their errors; re-running the sweep retries them", 1);
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  static SweepArgs args;
  auto* cmd = app.add_subcommand("sweep", "Run every configuration of a sweep file in worker processes (resumable)");
  cmd->add_option("file", args.file, "sweep TOML (e.g. scenarios/sweeps/nhtsa.toml)")->required();
  cmd->add_option("--jobs,-j", args.jobs, "worker processes");
  cmd->add_option("--db", args.db, "SQLite results file");
  cmd->add_option("--set", args.sets, "override a parameter in every run: key=value (repeatable)");
  cmd->add_option("--shard", args.shard, "run only share I of N (0-based I/N), e.g. a Slurm array task");
  cmd->add_flag("--keep-failed", args.keep_failed, "resume: leave runs stored as failed as they are (default: run them again)");
  cmd->add_flag("--allow-mixed-builds", args.allow_mixed_builds,
                "resume into a database holding runs of another build (git commit) of autocast");
  cmd->add_flag("--dry-run", args.dry_run, "print the run count (with --slurm also the job scripts); run nothing");
  cmd->add_option("--estimate-from", args.estimate_from,
                  "--dry-run: estimate the worker-hours from the wall time of the ok runs in this database "
                  "(e.g. the quick version's), per scenario")
      ->needs(cmd->get_option("--dry-run"));
  auto* repeat = cmd->add_option("--repeat", args.repeat,
                                 "repetitions: run seeds K+1..K+N of every configuration (K = --seed-offset, default 0); "
                                 "overrides the sweep file's repeat");
  auto* offset = cmd->add_option("--seed-offset", args.seed_offset,
                                 "with --repeat: the seed-set starts at K+1 (e.g. 100 for seeds 101..105 with --repeat 5)");
  auto* slurm = cmd->add_flag("--slurm", args.slurm,
                              "submit as a Slurm job array (a shard per task, --jobs cores each) and a merge job "
                              "into --db; re-run to resubmit only the shards that miss runs");
  slurm->excludes(cmd->get_option("--shard"));
  slurm->excludes(repeat);  // the Slurm tasks re-expand the file: put repeat = N in it instead
  slurm->excludes(offset);
  cmd->add_option("--tasks", args.slurm_opts.tasks, "--slurm: array tasks (shards); default min(runs, 100)")
      ->needs(slurm);
  cmd->add_option("--partition", args.slurm_opts.partition, "--slurm: sbatch partition")->needs(slurm);
  cmd->add_option("--time", args.slurm_opts.time, "--slurm: time limit per task (sbatch --time)")->needs(slurm);
  cmd->callback([repeat, offset] {
    args.repeat_given = repeat->count() > 0;
    args.seed_offset_given = offset->count() > 0;
    if (!args.slurm) return sweep_command(args);
    SlurmOptions o = args.slurm_opts;
    o.file = args.file;
    o.sets = args.sets;
    o.db = args.db;
    o.jobs = args.jobs;
    o.dry_run = args.dry_run;
    o.allow_mixed_builds = args.allow_mixed_builds;
    o.estimate_from = args.estimate_from;
    slurm_sweep(o);
  });
}

}  // namespace autocast::tools
