// `autocast sweep FILE --slurm` and `autocast sweep-status`: see tools/slurm.h.
//
// The work folder (OUT's stem + ".slurm" beside OUT) holds manifest.json (the sweep file, --set
// lines, shard count and every shard's run ids: what the folder is for), task.sh and merge.sh, the
// shard databases shard-I.sqlite, the jobs' logs, and `jobs` (the ids of the arrays and the merge
// job submitted). Every file is written whole (a temporary file renamed into place).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "results/store.h"
#include "tools/cli_util.h"
#include "tools/slurm.h"
#include "tools/sweep_plan.h"

namespace autocast::tools {
namespace {
namespace fs = std::filesystem;

// ---- processes ----------------------------------------------------------------------------------

struct ProcResult {
  int code = -1;           // exit code; -1 when killed or timed out
  bool timed_out = false;
  std::string out, err;
};

std::optional<std::string> find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string p = dir + "/" + name;
    if (access(p.c_str(), X_OK) == 0) return p;
  }
  return std::nullopt;
}

// Runs argv (looked up on PATH) with stdin from /dev/null; kills it after timeout_s.
ProcResult run_process(const std::vector<std::string>& argv, double timeout_s) {
  ProcResult r;
  int out[2], err[2];
  if (pipe(out) != 0 || pipe(err) != 0) fail("sweep", std::string("pipe: ") + std::strerror(errno), 1);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) fail("sweep", std::string("fork: ") + std::strerror(errno), 1);
  if (pid == 0) {
    const int null = open("/dev/null", O_RDONLY);
    dup2(null, STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    dup2(err[1], STDERR_FILENO);
    close(out[0]);
    close(err[0]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(out[1]);
  close(err[1]);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int open_fds = 2;
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  while (open_fds > 0) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      r.timed_out = true;
      break;
    }
    const int n = poll(fds, 2, static_cast<int>(left.count()));
    if (n < 0 && errno == EINTR) continue;
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP))) continue;
      char buf[4096];
      const ssize_t got = read(fds[k].fd, buf, sizeof buf);
      if (got > 0) {
        (k == 0 ? r.out : r.err).append(buf, static_cast<std::size_t>(got));
      } else {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  if (r.timed_out) kill(pid, SIGKILL);
  for (const auto& f : fds)
    if (f.fd >= 0) close(f.fd);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!r.timed_out && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  return r;
}

std::string last_line(const std::string& text) {
  std::string line, last;
  std::stringstream s(text);
  while (std::getline(s, line))
    if (!line.empty()) last = line;
  return last;
}

// How long a Slurm command may take before the controller counts as not answering.
double slurm_timeout_s() {
  const char* env = std::getenv("AUTOCAST_SLURM_TIMEOUT_S");
  if (!env) return 20.0;
  char* end = nullptr;
  const double v = std::strtod(env, &end);
  if (end == env || *end != '\0' || !(v > 0.0 && v <= 3600.0))
    fail("sweep", std::string("AUTOCAST_SLURM_TIMEOUT_S = '") + env + "': expected seconds in (0, 3600]");
  return v;
}

// Runs a Slurm client command; a failure or no answer ends the command with one line and exit 2.
std::string slurm(const std::vector<std::string>& argv) {
  const double timeout = slurm_timeout_s();
  const ProcResult r = run_process(argv, timeout);
  const char* conf = std::getenv("SLURM_CONF");
  const std::string where = conf ? std::string(" (SLURM_CONF=") + conf + ")" : std::string();
  if (r.timed_out) {
    char secs[32];
    std::snprintf(secs, sizeof secs, "%g", timeout);
    fail("sweep", "--slurm: the Slurm controller does not answer: " + argv[0] + " gave no answer within " + secs +
                      " s" + where);
  }
  if (r.code != 0)
    fail("sweep", "--slurm: " + argv[0] + " failed (exit " + std::to_string(r.code) + "): " +
                      (last_line(r.err).empty() ? last_line(r.out) : last_line(r.err)) + where);
  return r.out;
}

// Slurm is installed and its controller answers; else one line and exit 2, before anything is written.
void check_slurm() {
  for (const char* tool : {"sbatch", "sinfo", "squeue", "scancel"})
    if (!find_on_path(tool))
      fail("sweep", std::string("--slurm: ") + tool +
                        " not found on PATH: Slurm is not installed here (Debian: apt-get install slurm-client)");
  const double timeout = slurm_timeout_s();
  const ProcResult r = run_process({"sinfo", "-h", "-o", "%P"}, timeout);
  const char* conf = std::getenv("SLURM_CONF");
  const std::string where = conf ? std::string(" (SLURM_CONF=") + conf + ")" : std::string();
  if (r.timed_out) {
    char secs[32];
    std::snprintf(secs, sizeof secs, "%g", timeout);
    fail("sweep", "--slurm: the Slurm controller does not answer: sinfo gave no answer within " + std::string(secs) +
                      " s" + where);
  }
  if (r.code != 0)
    fail("sweep", "--slurm: the Slurm controller does not answer: sinfo: " + last_line(r.err) + where);
}

// ---- files --------------------------------------------------------------------------------------

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

// Written to a temporary file beside it and renamed into place: never half a file.
void write_whole(const fs::path& p, const std::string& text, bool executable = false) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) fail("sweep", p.string() + ": cannot write", 1);
  }
  if (executable) fs::permissions(tmp, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) fail("sweep", p.string() + ": cannot write: " + ec.message(), 1);
}

fs::path work_folder(const fs::path& out) { return out.parent_path() / (out.stem().string() + ".slurm"); }
fs::path shard_db(const fs::path& work, int k) { return work / ("shard-" + std::to_string(k) + ".sqlite"); }

// What a work folder is for: written at the first submission, checked at every later one.
struct Manifest {
  std::string sweep, file, out;
  std::vector<std::string> sets;
  std::vector<std::vector<std::string>> shards;  // run ids per shard
  bool operator==(const Manifest&) const = default;
};

std::string manifest_json(const Manifest& m) {
  nlohmann::json j = {{"sweep", m.sweep}, {"file", m.file}, {"sets", m.sets}, {"out", m.out},
                      {"tasks", m.shards.size()}, {"shards", m.shards}};
  return j.dump(1) + "\n";
}

std::optional<Manifest> read_manifest(const fs::path& p, const std::string& command) {
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  std::ifstream f(p);
  const auto j = nlohmann::json::parse(f, nullptr, false);
  Manifest m;
  try {
    if (j.is_discarded()) throw std::runtime_error("not JSON");
    m.sweep = j.at("sweep").get<std::string>();
    m.file = j.at("file").get<std::string>();
    m.out = j.at("out").get<std::string>();
    m.sets = j.at("sets").get<std::vector<std::string>>();
    m.shards = j.at("shards").get<std::vector<std::vector<std::string>>>();
    if (m.shards.empty()) throw std::runtime_error("no shards");
  } catch (const std::exception& e) {
    fail(command, p.string() + ": not a manifest written by autocast sweep --slurm (" + e.what() +
                      "); remove the folder to start over");
  }
  return m;
}

// Done / failed runs of one shard from its database. A database that does not exist yet holds none,
// and so does one that cannot be read as a store: a task that is creating it right now (its schema
// not yet committed), or one killed while doing so; `unreadable` then says why, and the shard's own
// sweep, which creates or refuses the file, is the judge.
RunCounts shard_counts(const fs::path& db, const std::vector<std::string>& ids, const std::string& label,
                       const std::string& command, bool check_builds_too, std::string* unreadable = nullptr) {
  const RunCounts none{0, 0, ids};  // nothing stored yet: every run is missing
  std::error_code ec;
  if (!fs::exists(db, ec) || fs::file_size(db, ec) == 0) return none;
  auto store = results::Store::open(db.string(), results::Store::Mode::kReadOnly);
  if (!store) {
    if (unreadable) *unreadable = store.error().message;
    return none;
  }
  const std::set<std::string> mine(ids.begin(), ids.end());
  if (auto st = check_runs_belong(*store, db.string(), mine, label); !st) fail(command, st.error());
  if (check_builds_too)
    if (auto st = check_builds(*store, db.string()); !st) fail(command, st.error());
  return take(count_runs(*store, ids));
}

struct Jobs {
  std::vector<std::string> arrays;  // array job ids whose tasks may still run
  std::vector<std::string> merges;
};

Jobs read_jobs(const fs::path& p) {
  Jobs j;
  std::ifstream f(p);
  std::string kind, id;
  while (f >> kind >> id) (kind == "array" ? j.arrays : j.merges).push_back(id);
  return j;
}

std::string jobs_text(const Jobs& j) {
  std::string t;
  for (const auto& a : j.arrays) t += "array " + a + "\n";
  for (const auto& m : j.merges) t += "merge " + m + "\n";
  return t;
}

bool all_of_chars(const std::string& s, const std::string& extra) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [&](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || extra.find(c) != std::string::npos;
  });
}

// sbatch --parsable prints "id" or "id;cluster".
std::string parse_job_id(const std::string& out, const std::string& what) {
  std::string id = out.substr(0, out.find_first_of(";\n"));
  if (!all_of_chars(id, ""))
    fail("sweep", "--slurm: sbatch gave no job id for the " + what + " (it printed '" + out + "')", 1);
  return id;
}

}  // namespace

void slurm_sweep(const SlurmOptions& o) {
  if (o.jobs < 1 || o.jobs > 256)
    fail("sweep", "--jobs = " + std::to_string(o.jobs) + ": expected 1..256 (cores per task)");
  if (!o.partition.empty() && !all_of_chars(o.partition, "_.,-"))
    fail("sweep", "--partition = '" + o.partition + "': expected a Slurm partition name (letters, digits, _.,-)");
  if (!o.time.empty() && !all_of_chars(o.time, ":-"))
    fail("sweep", "--time = '" + o.time + "': expected a Slurm time limit such as 30, 2:00:00 or 1-12");
  const SweepPlan plan = take(plan_sweep(o.file, o.sets));
  const int runs = static_cast<int>(plan.ids.size());

  std::error_code ec;
  const fs::path out = fs::absolute(o.db).lexically_normal();
  const fs::path work = work_folder(out);
  // The paths go into job scripts, one command a line.
  for (const std::string& p : {o.file, out.string()})
    if (p.find_first_of("\n\r") != std::string::npos) fail("sweep", "--slurm: a path with a line break: '" + p + "'");
  if (work == out)
    fail("sweep", "--db " + o.db + ": its work folder " + work.string() + " would be the database itself");
  const std::optional<Manifest> old = read_manifest(work / "manifest.json", "sweep");
  int tasks = o.tasks;
  if (old && tasks != -1 && tasks != static_cast<int>(old->shards.size()))
    fail("sweep", "--tasks = " + std::to_string(tasks) + ": " + work.string() + " holds a sweep in " +
                      std::to_string(old->shards.size()) + " shards; re-run with --tasks " +
                      std::to_string(old->shards.size()) + ", or remove the folder to start over");
  if (tasks == -1) tasks = old ? static_cast<int>(old->shards.size()) : std::min(runs, 100);
  if (tasks < 1 || tasks > runs)
    fail("sweep", "--tasks = " + std::to_string(tasks) + ": expected 1.." + std::to_string(runs) + " (" + o.file +
                      " has " + std::to_string(runs) + " runs, one task per shard)");

  Manifest now;
  now.sweep = plan.spec.name;
  now.file = fs::absolute(o.file).lexically_normal().string();
  now.out = out.string();
  now.sets = o.sets;
  for (int k = 0; k < tasks; ++k) now.shards.push_back(shard_ids(plan, k, tasks));
  auto described = [](const std::string& file, const std::vector<std::string>& sets) {
    return sets.empty() ? file : file + " --set " + join(sets, " --set ");
  };
  if (old && old->shards != now.shards)
    fail("sweep", work.string() + " was made for another sweep (" + described(old->file, old->sets) +
                      "): its runs differ from those of " + described(now.file, o.sets) +
                      "; use another --db, or remove the folder");

  // Which shards still miss runs (a failed run is missing too: its shard's sweep runs it again).
  std::vector<int> missing_runs(static_cast<std::size_t>(tasks), 0);
  int missing_total = 0;
  std::set<std::string> missing_ids;
  for (int k = 0; k < tasks; ++k) {
    const auto& ids = now.shards[static_cast<std::size_t>(k)];
    const std::string label = "shard " + std::to_string(k) + "/" + std::to_string(tasks) + " of " + o.file;
    const RunCounts c = shard_counts(shard_db(work, k), ids, label, "sweep", !o.allow_mixed_builds);
    missing_runs[static_cast<std::size_t>(k)] = static_cast<int>(c.missing.size());
    missing_total += missing_runs[static_cast<std::size_t>(k)];
    missing_ids.insert(c.missing.begin(), c.missing.end());
  }

  if (!o.dry_run) check_slurm();

  // Jobs of an earlier submission: tasks still queued or running keep their shard (no second writer),
  // and the new merge waits for them too; a merge job still waiting is replaced.
  Jobs before = read_jobs(work / "jobs");
  std::map<int, std::string> active;                 // shard -> "arrayid_task" still queued or running
  std::vector<std::string> old_merges, stuck_merges;  // still queued; of those, never runnable
  if (!o.dry_run && (!before.arrays.empty() || !before.merges.empty())) {
    const std::set<std::string> arrays(before.arrays.begin(), before.arrays.end());
    const std::set<std::string> merges(before.merges.begin(), before.merges.end());
    std::stringstream lines(slurm({"squeue", "--me", "-h", "-r", "-o", "%F %K %T %r"}));
    std::string line;
    while (std::getline(lines, line)) {
      std::stringstream f(line);
      std::string job, task, state, reason;
      f >> job >> task >> state >> reason;
      if (arrays.count(job) && all_of_chars(task, "")) {
        const int k = std::atoi(task.c_str());
        if (k >= 0 && k < tasks) active[k] = job + "_" + task;
      } else if (merges.count(job)) {
        old_merges.push_back(job);
        if (reason == "DependencyNeverSatisfied") stuck_merges.push_back(job);
      }
    }
  }
  std::vector<int> submit;
  for (int k = 0; k < tasks; ++k)
    if (missing_runs[static_cast<std::size_t>(k)] > 0 && !active.count(k)) submit.push_back(k);

  std::printf("sweep %s: %d runs in %d shards, %d runs missing", plan.spec.name.c_str(), runs, tasks, missing_total);
  if (!active.empty()) std::printf(", %zu shards still queued or running", active.size());
  std::printf(" -> %s (work folder %s)\n", out.string().c_str(), work.string().c_str());

  if (submit.empty() && !o.dry_run) {
    if (!old_merges.empty() && stuck_merges.size() < old_merges.size()) {
      std::printf("nothing to submit: merge job %s still waits for its tasks (autocast sweep-status --db %s)\n",
                  old_merges.front().c_str(), o.db.c_str());
      return;
    }
    if (active.empty() && fs::exists(out, ec)) {
      auto store = results::Store::open(out.string(), results::Store::Mode::kReadOnly);
      if (store && take(count_runs(*store, plan.ids)).ok == plan.ids.size()) {
        std::printf("nothing to submit: all %d runs are in %s\n", runs, out.string().c_str());
        return;
      }
    }
  }

  // The scripts. Paths and values are shell-quoted; options that change between submissions
  // (--array, --dependency) and the log paths go on sbatch's command line.
  const std::string bin = fs::read_symlink("/proc/self/exe", ec).string();
  std::string sets;
  for (const auto& s : o.sets) sets += " --set " + shell_quote(s);
  const std::string job_name = all_of_chars(plan.spec.name, "_.-") ? plan.spec.name : "sweep";
  std::string header = "#SBATCH --job-name=autocast-" + job_name + "\n";
  if (!o.partition.empty()) header += "#SBATCH --partition=" + o.partition + "\n";
  const std::string task_sh =
      "#!/bin/bash\n# One shard of " + now.file + " per array task (written by autocast sweep --slurm).\n" + header +
      "#SBATCH --cpus-per-task=" + std::to_string(o.jobs) + "\n" +
      (o.time.empty() ? "" : "#SBATCH --time=" + o.time + "\n") +
      "set -eu\n"
      "# A sweep worker per allocated core.\n"
      "jobs=${SLURM_CPUS_PER_TASK:-1}\n"
      "exec " + shell_quote(bin) + " sweep " + shell_quote(now.file) + sets +
      " --shard \"$SLURM_ARRAY_TASK_ID/" + std::to_string(tasks) + "\" --db " + shell_quote(work.string()) +
      "/shard-\"$SLURM_ARRAY_TASK_ID\".sqlite --jobs \"$jobs\"" +
      (o.allow_mixed_builds ? " --allow-mixed-builds" : "") + "\n";
  std::string inputs;
  for (int k = 0; k < tasks; ++k) inputs += " " + shell_quote(shard_db(work, k).string());
  const std::string merge_sh =
      "#!/bin/bash\n# Merges the shard databases of " + now.file + " into " + now.out +
      " once every task succeeded (written by autocast sweep --slurm).\n" + header + "set -eu\n" +
      // --update: a resubmission merges again into the first merge's output (merge refuses an existing one otherwise).
      "exec " + shell_quote(bin) + " merge --sweep " + shell_quote(now.file) + sets + " --update " +
      (o.allow_mixed_builds ? "--allow-mixed-builds " : "") + shell_quote(now.out) + inputs + "\n";

  std::vector<std::string> indices;
  for (int k : submit) indices.push_back(std::to_string(k));
  std::vector<std::string> array_cmd = {"sbatch", "--parsable", "--array=" + join(indices, ","),
                                        "--output=" + (work / "task-%a.log").string(), (work / "task.sh").string()};
  std::vector<std::string> deps;
  for (const auto& [k, job_task] : active) deps.push_back(job_task);
  auto merge_cmd = [&](const std::string& array_id) {
    std::vector<std::string> d = deps;
    if (!array_id.empty()) d.insert(d.begin(), array_id);
    std::vector<std::string> cmd = {"sbatch", "--parsable", "--output=" + (work / "merge.log").string()};
    if (!d.empty()) cmd.push_back("--dependency=afterok:" + join(d, ":"));
    cmd.push_back((work / "merge.sh").string());
    return cmd;
  };

  if (o.dry_run) {
    std::vector<std::string> shown;
    for (int k : submit)
      shown.push_back(std::to_string(k) + " (" + std::to_string(missing_runs[static_cast<std::size_t>(k)]) + " runs)");
    std::printf("shards to submit: %s\n", shown.empty() ? "none" : join(shown, ", ").c_str());
    if (!o.estimate_from.empty()) {
      // The runs the shards still miss, priced as `sweep --dry-run` prices them; tasks run at once.
      std::vector<std::size_t> missing;
      for (std::size_t k = 0; k < plan.ids.size(); ++k)
        if (missing_ids.count(plan.ids[k])) missing.push_back(k);
      const std::string what = "workers (" + std::to_string(tasks) + " tasks x " + std::to_string(o.jobs) + ")";
      std::printf("%s\n", cost_line(take(estimate_cost(plan.runs, missing, o.estimate_from)), tasks * o.jobs, what,
                                    o.estimate_from).c_str());
    }
    std::vector<std::string> quoted;
    if (!submit.empty()) {
      for (const auto& a : array_cmd) quoted.push_back(shell_quote(a));
      std::printf("\n# %s\n%s", join(quoted, " ").c_str(), task_sh.c_str());
      quoted.clear();
    }
    for (const auto& a : merge_cmd(submit.empty() ? "" : "ARRAY_JOB_ID")) quoted.push_back(shell_quote(a));
    std::printf("\n# %s\n%s", join(quoted, " ").c_str(), merge_sh.c_str());
    std::printf("\ndry run: nothing written or submitted\n");
    return;
  }

  fs::create_directories(work, ec);
  if (ec) fail("sweep", work.string() + ": cannot create the work folder: " + ec.message());
  if (!old) write_whole(work / "manifest.json", manifest_json(now));
  write_whole(work / "task.sh", task_sh, true);
  write_whole(work / "merge.sh", merge_sh, true);

  Jobs after;
  for (const auto& [k, job_task] : active) {
    const std::string job = job_task.substr(0, job_task.find('_'));
    if (std::find(after.arrays.begin(), after.arrays.end(), job) == after.arrays.end()) after.arrays.push_back(job);
  }
  std::string array_id;
  if (!submit.empty()) {
    array_id = parse_job_id(slurm(array_cmd), "job array");
    after.arrays.push_back(array_id);
    write_whole(work / "jobs", jobs_text(after));
  }
  // The earlier merge job would merge before the resubmitted shards are in (or never run at all).
  if (!old_merges.empty()) {
    std::vector<std::string> cmd = {"scancel"};
    cmd.insert(cmd.end(), old_merges.begin(), old_merges.end());
    slurm(cmd);
  }
  const std::string merge_id = parse_job_id(slurm(merge_cmd(array_id)), "merge job");
  after.merges.push_back(merge_id);
  write_whole(work / "jobs", jobs_text(after));
  if (!submit.empty())
    std::printf("submitted shards %s as job array %s (%d core%s each) and merge job %s -> %s\n",
                join(indices, ",").c_str(), array_id.c_str(), o.jobs, o.jobs == 1 ? "" : "s", merge_id.c_str(),
                out.string().c_str());
  else
    std::printf("submitted merge job %s -> %s\n", merge_id.c_str(), out.string().c_str());
  std::printf("progress: autocast sweep-status --db %s; re-run this command after a failed or cancelled task\n",
              o.db.c_str());
}

void add_sweep_status_command(CLI::App& app) {
  static std::string db;
  auto* cmd = app.add_subcommand("sweep-status", "Runs done / total per shard of a sweep submitted with sweep --slurm");
  cmd->add_option("--db", db, "the merged database given to sweep --slurm (its work folder is beside it)")->required();
  cmd->callback([] {
    std::error_code ec;
    const fs::path out = fs::absolute(db).lexically_normal();
    const fs::path work = work_folder(out);
    const auto m = read_manifest(work / "manifest.json", "sweep-status");
    if (!m)
      fail("sweep-status",
           (work / "manifest.json").string() + " not found: no sweep was submitted with --slurm --db " + db);
    std::size_t total = 0, done = 0, failed = 0;
    for (const auto& s : m->shards) total += s.size();
    std::printf("sweep %s (%s%s): %zu runs in %zu shards -> %s\n", m->sweep.c_str(), m->file.c_str(),
                m->sets.empty() ? "" : (" --set " + join(m->sets, " --set ")).c_str(), total, m->shards.size(),
                m->out.c_str());
    std::printf("%5s %6s %6s %6s  %s\n", "shard", "done", "failed", "total", "database");
    for (std::size_t k = 0; k < m->shards.size(); ++k) {
      const fs::path sdb = shard_db(work, static_cast<int>(k));
      std::string unreadable;
      const RunCounts c = shard_counts(sdb, m->shards[k], "shard " + std::to_string(k) + " of " + m->file,
                                       "sweep-status", false, &unreadable);
      done += c.ok;
      failed += c.failed;
      const std::string note = !fs::exists(sdb, ec) ? " (not started)"
                               : unreadable.empty()  ? ""
                                                     : " (unreadable: " + unreadable + ")";
      std::printf("%5zu %6zu %6zu %6zu  %s%s\n", k, c.ok, c.failed, m->shards[k].size(), sdb.string().c_str(),
                  note.c_str());
    }
    std::printf("%5s %6zu %6zu %6zu\n", "all", done, failed, total);
    std::size_t merged = 0;
    if (fs::exists(out, ec)) {
      auto store = take(results::Store::open(out.string(), results::Store::Mode::kReadOnly));
      std::vector<std::string> ids;
      for (const auto& s : m->shards) ids.insert(ids.end(), s.begin(), s.end());
      merged = take(count_runs(store, ids)).ok;
    }
    std::printf("merged: %s holds %zu of %zu runs\n", m->out.c_str(), merged, total);
  });
}

}  // namespace autocast::tools
