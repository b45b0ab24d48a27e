// `autocast sweep` end to end: same rows with one worker or two, resume after a kill without loss or
// duplicates, shards that add up, bad sweep files rejected before anything is written, no resume
// into a database of another build without --allow-mixed-builds, merge --sweep refusing a database
// of another sweep, and --dry-run (with and without --slurm) writing nothing.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <thread>

#include "results/store.h"

namespace {
namespace fs = std::filesystem;
using autocast::results::Store;

const std::string kSweep = AUTOCAST_SOURCE_DIR "/tools/tests/data/small_sweep.toml";
const std::string kTinySweep = AUTOCAST_SOURCE_DIR "/tools/tests/data/tiny_sweep.toml";

int sh(const std::string& args, std::string* out = nullptr) {
  FILE* p = popen((std::string(AUTOCAST_BIN) + " " + args + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf{};
  std::string text;
  while (std::fgets(buf.data(), buf.size(), p)) text += buf.data();
  if (out) *out = text;
  return WEXITSTATUS(pclose(p));
}

std::string fresh(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "autocast_sweep_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(p.string() + ext);
  return p.string();
}

// run id -> (outcome, closest distance), the rows that must not depend on how the sweep ran.
std::map<std::string, std::pair<std::string, double>> outcomes(const std::string& db) {
  auto store = Store::open(db, Store::Mode::kExisting);
  EXPECT_TRUE(store.ok()) << store.error().message;
  std::map<std::string, std::pair<std::string, double>> m;
  auto rows = store->load_outcomes();  // keep the Expected alive while iterating
  EXPECT_TRUE(rows.ok());
  for (const auto& row : *rows)
    m[row.run.run_id] = {autocast::results::outcome_name(row.result.outcome), row.result.closest_distance_m};
  return m;
}

TEST(Sweep, OneOrTwoWorkersGiveIdenticalOutcomes) {
  const std::string a = fresh("jobs1.sqlite"), b = fresh("jobs2.sqlite");
  ASSERT_EQ(sh("sweep " + kSweep + " --jobs 1 --db " + a), 0);
  ASSERT_EQ(sh("sweep " + kSweep + " --jobs 2 --db " + b), 0);
  const auto oa = outcomes(a), ob = outcomes(b);
  EXPECT_EQ(oa.size(), 12u);
  EXPECT_EQ(oa, ob);
}

TEST(Sweep, ResumesAfterAKillWithoutLossOrDuplicates) {
  const std::string db = fresh("killed.sqlite");
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    execl(AUTOCAST_BIN, AUTOCAST_BIN, "sweep", kSweep.c_str(), "--jobs", "2", "--db", db.c_str(), nullptr);
    _exit(127);
  }
  setpgid(pid, pid);
  // Kill the whole sweep (parent and workers) once a few runs are in.
  for (int i = 0; i < 200; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(db)) {
      auto s = Store::open(db, Store::Mode::kExisting);
      if (!s) continue;
      auto runs = s->list_runs();
      if (runs && runs->size() >= 3) break;
    }
  }
  kill(-pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  const auto before = outcomes(db).size();
  EXPECT_LT(before, 12u) << "the sweep finished before it could be killed; the test proves nothing";
  std::string out;
  ASSERT_EQ(sh("sweep " + kSweep + " --jobs 2 --db " + db, &out), 0) << out;
  EXPECT_NE(out.find(std::to_string(before) + " already stored"), std::string::npos) << out;
  auto store = Store::open(db, Store::Mode::kExisting);
  ASSERT_TRUE(store.ok());
  auto runs = store->list_runs();
  ASSERT_TRUE(runs.ok());
  EXPECT_EQ(runs->size(), 12u);
  std::set<std::string> ids;
  for (const auto& r : *runs) ids.insert(r.run_id);
  EXPECT_EQ(ids.size(), 12u);
  // A second resume has nothing left to do.
  ASSERT_EQ(sh("sweep " + kSweep + " --db " + db, &out), 0);
  EXPECT_NE(out.find("12 already stored, 0 to run"), std::string::npos) << out;
}

TEST(Sweep, ShardsMergeIntoTheWholeSweep) {
  const std::string s0 = fresh("shard0.sqlite"), s1 = fresh("shard1.sqlite"), whole = fresh("whole.sqlite"),
                    merged = fresh("merged.sqlite");
  ASSERT_EQ(sh("sweep " + kSweep + " --shard 0/2 --db " + s0), 0);
  ASSERT_EQ(sh("sweep " + kSweep + " --shard 1/2 --db " + s1), 0);
  ASSERT_EQ(sh("sweep " + kSweep + " --jobs 2 --db " + whole), 0);
  EXPECT_EQ(outcomes(s0).size() + outcomes(s1).size(), 12u);
  ASSERT_EQ(sh("merge " + merged + " " + s0 + " " + s1 + " " + s0), 0);
  EXPECT_EQ(outcomes(merged), outcomes(whole));
}

TEST(Sweep, BadSweepFilesWriteNothing) {
  const std::string db = fresh("bad.sqlite");
  const fs::path bad = fs::temp_directory_path() / "autocast_sweep_test" / "bad_axis.toml";
  FILE* f = std::fopen(bad.c_str(), "w");
  std::fputs("scenarios = [\"red_light\"]\n[axes]\nwarp = [1]\n", f);
  std::fclose(f);
  std::string out;
  EXPECT_EQ(sh("sweep " + bad.string() + " --db " + db, &out), 2);
  EXPECT_NE(out.find("axes.warp: unknown parameter"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(db));
  EXPECT_EQ(sh("sweep /nonexistent/sweep.toml --db " + db, &out), 2);
  EXPECT_NE(out.find("sweep file not found"), std::string::npos) << out;
}

// Resuming into a database that holds a run of another build is refused with one line naming both
// builds (nothing runs); --allow-mixed-builds resumes, skipping the stored run.
TEST(Sweep, RefusesToMixBuildsUnlessAllowed) {
  const std::string db = fresh("mixed.sqlite");
  std::string out;
  ASSERT_EQ(sh("sweep " + kTinySweep + " --db " + db, &out), 0) << out;
  std::string mine;
  {
    auto store = Store::open(db, Store::Mode::kExisting);
    ASSERT_TRUE(store.ok()) << store.error().message;
    auto rows = store->load_outcomes();
    ASSERT_TRUE(rows.ok());
    ASSERT_EQ(rows->size(), 1u);
    autocast::results::OutcomeRow row = rows->at(0);
    mine = row.run.build;
    ASSERT_FALSE(mine.empty());
    // The same sweep again resumes: every run has this build.
    ASSERT_EQ(sh("sweep " + kTinySweep + " --db " + db, &out), 0) << out;
    EXPECT_NE(out.find("1 already stored, 0 to run"), std::string::npos) << out;
    row.run.build = mine == "0123456789ab" ? "ba9876543210" : "0123456789ab";
    ASSERT_TRUE(store->write_run(row.run, row.result).ok());
  }
  const std::string other = mine == "0123456789ab" ? "ba9876543210" : "0123456789ab";
  EXPECT_EQ(sh("sweep " + kTinySweep + " --db " + db, &out), 2) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(out.find(db + " holds 1 run from build " + other + " (this is " + mine + ")"), std::string::npos) << out;
  EXPECT_NE(out.find("--allow-mixed-builds"), std::string::npos) << out;
  EXPECT_EQ(sh("sweep " + kTinySweep + " --allow-mixed-builds --db " + db, &out), 0) << out;
  EXPECT_NE(out.find("1 already stored, 0 to run"), std::string::npos) << out;
}

// --dry-run --estimate-from prices each run at its scenario's mean wall time in the sample (ok runs
// only), a scenario the sample lacks at the sample's overall mean.
TEST(Sweep, DryRunEstimatesWorkerHoursFromASample) {
  const std::string sample = fresh("sample.sqlite");
  {
    auto store = Store::open(sample);
    ASSERT_TRUE(store.ok()) << store.error().message;
    const auto put = [&](const char* id, const char* scenario, double wall_s, bool ok) {
      autocast::results::RunRecord r;
      r.run_id = id;
      r.scenario = scenario;
      r.mode = "none";
      r.params_json = "{}";
      r.program_version = "0.1.0";
      r.wall_s = wall_s;
      r.status = ok ? autocast::results::RunStatus::kOk : autocast::results::RunStatus::kFailed;
      autocast::results::RunResult res;
      ASSERT_TRUE(store->write_run(r, ok ? std::optional(res) : std::nullopt).ok());
    };
    put("a", "left_turn", 3600, true);
    put("b", "left_turn", 7200, true);
    put("c", "highway", 18000, true);
    put("d", "left_turn", 99999, false);  // failed runs do not count
  }
  const std::string db = fresh("estimate.sqlite");
  std::string text;
  // small_sweep: 6 left_turn runs at 5400 s, 6 red_light runs at the overall mean 9600 s = 25 h.
  ASSERT_EQ(sh("sweep " + kSweep + " --dry-run --jobs 2 --estimate-from " + sample + " --db " + db, &text), 0) << text;
  EXPECT_NE(text.find("estimate: 25.0 worker-hours for the 12 runs to run (12.5 h with 2 workers), from 3 runs"),
            std::string::npos) << text;
  EXPECT_NE(text.find("6 runs of scenarios it lacks"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(db));
  // With --slurm the same runs, run by 3 tasks of 2 workers at once.
  ASSERT_EQ(sh("sweep " + kSweep + " --slurm --tasks 3 --jobs 2 --dry-run --estimate-from " + sample + " --db " + db, &text),
            0) << text;
  EXPECT_NE(text.find("estimate: 25.0 worker-hours for the 12 runs to run (4.2 h with 6 workers (3 tasks x 2)), from 3 runs"),
            std::string::npos) << text;
  EXPECT_FALSE(fs::exists(db));
  EXPECT_EQ(sh("sweep " + kSweep + " --dry-run --estimate-from " + fresh("none.sqlite") + " --db " + db, &text), 2) << text;
}

}  // namespace

namespace {

// merge --sweep FILE takes shard databases of FILE and refuses one of another sweep file with one
// line and exit 2, before it creates the output.
TEST(Sweep, MergeWithSweepRefusesADatabaseOfAnotherSweep) {
  const std::string tiny = fresh("tiny_for_merge.sqlite"), out = fresh("merge_refused.sqlite"),
                    ok = fresh("merge_accepted.sqlite");
  std::string text;
  ASSERT_EQ(sh("sweep " + kTinySweep + " --db " + tiny, &text), 0) << text;
  EXPECT_EQ(sh("merge --sweep " + kSweep + " " + out + " " + tiny, &text), 2) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_NE(text.find(tiny + " holds 1 of 1 runs that are not in " + kSweep), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(sh("merge --sweep " + kTinySweep + " " + ok + " " + tiny, &text), 0) << text;
  EXPECT_EQ(outcomes(ok), outcomes(tiny));
}

// --dry-run counts runs (with --slurm: shards and both job scripts) and writes nothing; sweep-status
// without a submitted sweep is one line and exit 2.
TEST(Sweep, DryRunWritesNothing) {
  const std::string db = fresh("dry.sqlite");
  const fs::path work = fs::path(db).parent_path() / "dry.slurm";
  fs::remove_all(work);
  std::string text;
  ASSERT_EQ(sh("sweep " + kSweep + " --dry-run --db " + db, &text), 0) << text;
  EXPECT_NE(text.find("12 runs, 0 already stored, 12 to run"), std::string::npos) << text;
  ASSERT_EQ(sh("sweep " + kSweep + " --slurm --tasks 3 --jobs 2 --dry-run --db " + db, &text), 0) << text;
  for (const char* want : {"12 runs in 3 shards, 12 runs missing", "'--array=0,1,2'", "#SBATCH --cpus-per-task=2",
                           "--shard \"$SLURM_ARRAY_TASK_ID/3\"", "merge --sweep", "nothing written or submitted"})
    EXPECT_NE(text.find(want), std::string::npos) << want << "\n" << text;
  EXPECT_FALSE(fs::exists(db));
  EXPECT_FALSE(fs::exists(work));
  EXPECT_EQ(sh("sweep-status --db " + db, &text), 2) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_NE(text.find("manifest.json not found"), std::string::npos) << text;
  EXPECT_EQ(sh("sweep " + kSweep + " --tasks 3 --db " + db, &text), 2) << text;  // --tasks needs --slurm
}

}  // namespace
