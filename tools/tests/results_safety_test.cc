// The results commands never destroy, hide or misreport results (issue 36): no command writes over
// one of its inputs or an existing database, readers write nothing (a read-only folder reads), merge
// resolves conflicts by rule, `runs` prints one short line per run, bad paths exit 2 before the work.
// The databases are made with the Store API, so no case needs SUMO.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "results/store.h"
#include "tools/tests/cli_runner.h"

namespace {
namespace fs = std::filesystem;
using autocast::results::Outcome;
using autocast::results::RunRecord;
using autocast::results::RunResult;
using autocast::results::RunStatus;
using autocast::results::SeriesRow;
using autocast::results::Store;
using autocast::test::CliResult;
using autocast::test::run_cli;

// A folder of its own per test, writable by everyone (the read-only cases run as user nobody).
fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::temp_directory_path() / "autocast_results_safety" /
                     (std::string(info->test_suite_name()) + "." + info->name());
  std::error_code ec;
  if (fs::exists(d)) fs::permissions(d, fs::perms::all, ec);
  fs::remove_all(d, ec);
  fs::create_directories(d);
  fs::permissions(d, fs::perms::all);
  return d;
}

std::string bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

// Parameters as a stored run has them: some 60 keys (~2 KB of JSON), delta_s as given.
std::string params_json(double delta_s) {
  std::string j = "{\"collider_speed_kmh\": 30, \"delta_s\": " + std::to_string(delta_s);
  for (int k = 0; k < 60; ++k) j += ", \"radio.parameter_number_" + std::to_string(k) + "\": " + std::to_string(k * 1.5);
  return j + "}";
}

RunRecord run_record(const std::string& id, double delta_s = 0.0, const std::string& build = "3f73eb4a1b2c") {
  RunRecord r;
  r.run_id = id;
  r.scenario = "red_light";
  r.mode = "single";
  r.params_json = params_json(delta_s);
  r.seed = 7;
  r.program_version = "0.1.0";
  r.build = build;
  r.wall_s = 1.25;
  r.sim_s = 30.0;
  return r;
}

RunResult result(Outcome o = Outcome::kSafe, double closest_m = 5.0) {
  RunResult r;
  r.outcome = o;
  r.closest_distance_m = closest_m;
  return r;
}

// A store with runs `ids` (ok, safe unless `outcome`), each with a short series and a geo reference,
// so `export --geojson` succeeds on it.
fs::path make_db(const fs::path& path, const std::vector<std::string>& ids, Outcome outcome = Outcome::kSafe,
                 const std::string& build = "3f73eb4a1b2c") {
  auto store = Store::open(path.string());
  EXPECT_TRUE(store.ok()) << store.error().message;
  autocast::results::RunExtras extras;
  extras.geo = autocast::results::GeoReference{"+proj=utm +zone=32 +ellps=WGS84 +datum=WGS84 +units=m +no_defs",
                                               -691184.23, -5335055.29};
  const std::vector<SeriesRow> series = {{0.0, "ego", 100.0, 100.0, 0.0, 10.0}, {0.1, "ego", 101.0, 100.0, 0.0, 10.0}};
  for (std::size_t k = 0; k < ids.size(); ++k)
    EXPECT_TRUE(store->write_run(run_record(ids[k], 0.5 * static_cast<double>(k), build), result(outcome), series, {}, {},
                                 extras).ok());
  return path;
}

std::string nobody() { return geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : ""; }

CliResult run_as_nobody(const std::string& args) {
  const std::string cmd = nobody() + AUTOCAST_BIN + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}

void expect_refused(const CliResult& r, const std::string& part) {
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(part), std::string::npos) << "wanted '" << part << "' in: " << r.out;
  EXPECT_EQ(lines(r.out), 1u) << r.out;
}

// --- the property: for every subcommand that writes, its output path = one of its inputs, or = an
// existing database, is refused (exit 2, one line) and the input and that database keep their bytes.

struct Writer {
  std::string name;
  // The command line with its input database IN and its output OUT.
  std::string (*args)(const std::string& in, const std::string& out);
};

const Writer kWriters[] = {
    {"export", [](const std::string& in, const std::string& out) { return "export --db " + in + " --run r0 --geojson " + out; }},
    {"export_force", [](const std::string& in, const std::string& out) {
       return "export --db " + in + " --run r0 --force --geojson " + out;
     }},
    {"render", [](const std::string& in, const std::string& out) { return "render --db " + in + " --run r0 --out " + out; }},
    {"merge", [](const std::string& in, const std::string& out) { return "merge " + out + " " + in; }},
    {"merge_update", [](const std::string& in, const std::string& out) { return "merge --update " + out + " " + in; }},
    {"report", [](const std::string& in, const std::string& out) { return "report --db " + in + " --out " + out; }},
};

void PrintTo(const Writer& w, std::ostream* os) { *os << w.name; }

class WritingCommand : public ::testing::TestWithParam<Writer> {};

TEST_P(WritingCommand, NeverWritesOverItsInputOrAnExistingDatabase) {
  const fs::path dir = test_dir();
  // Named like the command's output (.png, .geojson, ...) would be: only the content says "database".
  for (const char* name : {"in.sqlite", "in.png", "in.geojson"}) {
    const fs::path in = make_db(dir / name, {"r0", "r1"});
    const fs::path other = make_db(dir / (std::string("other_") + name), {"o0"});
    const std::string in_before = bytes(in), other_before = bytes(other);
    const CliResult self = run_cli(GetParam().args(in.string(), in.string()));
    EXPECT_EQ(self.code, 2) << name << ": " << self.out;
    EXPECT_EQ(lines(self.out), 1u) << self.out;
    const CliResult onto = run_cli(GetParam().args(in.string(), other.string()));
    // merge --update is asked to replace `other` by design; it still must not touch its input.
    if (GetParam().name != "merge_update") {
      EXPECT_EQ(onto.code, 2) << name << ": " << onto.out;
      EXPECT_EQ(lines(onto.out), 1u) << onto.out;
      EXPECT_EQ(bytes(other), other_before) << name;
    }
    EXPECT_EQ(bytes(in), in_before) << name;
    for (const char* side : {"-wal", "-shm"}) EXPECT_FALSE(fs::exists(in.string() + side)) << in << side;
  }
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

INSTANTIATE_TEST_SUITE_P(All, WritingCommand, ::testing::ValuesIn(kWriters), [](const auto& info) { return info.param.name; });

// --- export

TEST(Export, RefusesAnExistingFileUnlessForcedAndNeverTheDatabase) {
  const fs::path dir = test_dir();
  const fs::path db = make_db(dir / "x.sqlite", {"r0"});
  const std::string db_before = bytes(db);
  // The run's own database as the output: the bug destroyed it (exit 0, 303 KB -> 66 KB GeoJSON).
  expect_refused(run_cli("export --db " + db.string() + " --run r0 --geojson " + db.string()),
                 "is the input '" + db.string() + "'");
  expect_refused(run_cli("export --db " + db.string() + " --run r0 --force --geojson " + db.string()), "is the input");
  EXPECT_EQ(bytes(db), db_before);
  EXPECT_EQ(run_cli("runs --db " + db.string()).code, 0);

  // Any existing file (it overwrote a run's .net.xml): refused without --force, replaced with it.
  const fs::path net = dir / "run.net.xml";
  std::ofstream(net) << "<net/>\n";
  expect_refused(run_cli("export --db " + db.string() + " --run r0 --geojson " + net.string()),
                 "already exists; pass --force to replace it");
  EXPECT_EQ(bytes(net), "<net/>\n");
  const CliResult forced = run_cli("export --db " + db.string() + " --run r0 --force --geojson " + net.string());
  ASSERT_EQ(forced.code, 0) << forced.out;
  EXPECT_NE(bytes(net).find("FeatureCollection"), std::string::npos);

  const fs::path fresh = dir / "fresh.geojson";
  const CliResult ok = run_cli("export --db " + db.string() + " --run r0 --geojson " + fresh.string());
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(bytes(fresh).find("FeatureCollection"), std::string::npos);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

// Into a folder that does not exist: bad input (exit 2) with the reason, before reading anything.
TEST(Export, IntoAMissingFolderSaysWhyAndExitsTwo) {
  const fs::path dir = test_dir();
  const fs::path db = make_db(dir / "x.sqlite", {"r0"});
  expect_refused(run_cli("export --db " + db.string() + " --run r0 --geojson " + (dir / "no/such/out.geojson").string()),
                 "folder '" + (dir / "no/such").string() + "' does not exist");
  expect_refused(run_cli("export --db " + db.string() + " --run r0 --geojson " + dir.string()), "is a folder");
}

// --- render

// A folder as --out is refused at once (it rendered for 9 s, then failed to rename, exit 1).
TEST(Render, OutputFolderIsRefusedUpFront) {
  const fs::path dir = test_dir();
  const fs::path db = make_db(dir / "x.sqlite", {"r0"});
  fs::create_directories(dir / "frames.png");
  expect_refused(run_cli("render --db " + db.string() + " --run r0 --out " + (dir / "frames.png").string()),
                 "--out '" + (dir / "frames.png").string() + "' is a folder");
  expect_refused(run_cli("render --db " + db.string() + " --run r0 --out " + dir.string()), "is a folder");
}

// --- merge

TEST(Merge, OkBeatsFailedAndConflictsNameBothInputs) {
  const fs::path dir = test_dir();
  const fs::path good = make_db(dir / "good.sqlite", {"r0", "r1"});
  const fs::path bad = dir / "bad.sqlite";
  {
    auto store = Store::open(bad.string());
    ASSERT_TRUE(store.ok());
    RunRecord failed = run_record("r0");
    failed.status = RunStatus::kFailed;
    failed.error = "worker died";
    ASSERT_TRUE(store->write_run(failed, std::nullopt).ok());
  }
  // The failed copy later on the command line used to replace the ok one, silently.
  const CliResult m = run_cli("merge " + (dir / "m.sqlite").string() + " " + good.string() + " " + bad.string());
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_NE(m.out.find("1 failed copies superseded by ok ones"), std::string::npos) << m.out;
  const CliResult runs = run_cli("runs --db " + (dir / "m.sqlite").string());
  EXPECT_NE(runs.out.find("2 runs"), std::string::npos) << runs.out;
  EXPECT_EQ(runs.out.find("failed"), std::string::npos) << runs.out;

  const fs::path crash = make_db(dir / "crash.sqlite", {"r0"}, Outcome::kCrash);
  expect_refused(run_cli("merge " + (dir / "c.sqlite").string() + " " + good.string() + " " + crash.string()),
                 "run r0 is ok in both '" + good.string() + "' (safe");
  EXPECT_FALSE(fs::exists(dir / "c.sqlite"));
}

TEST(Merge, RefusesMixedBuildsUnlessAllowed) {
  const fs::path dir = test_dir();
  const fs::path a = make_db(dir / "a.sqlite", {"r0"});
  const fs::path b = make_db(dir / "b.sqlite", {"r1"}, Outcome::kSafe, "0123456789ab");
  expect_refused(run_cli("merge " + (dir / "m.sqlite").string() + " " + a.string() + " " + b.string()),
                 "runs of 2 builds");
  EXPECT_FALSE(fs::exists(dir / "m.sqlite"));
  const CliResult ok = run_cli("merge --allow-mixed-builds " + (dir / "m.sqlite").string() + " " + a.string() + " " + b.string());
  EXPECT_EQ(ok.code, 0) << ok.out;
}

// --update merges into an existing output (a Slurm re-merge after resubmitted shards): its runs count
// as the first input, and the result replaces it in one rename.
TEST(Merge, UpdateKeepsTheOutputsRunsByTheSameRules) {
  const fs::path dir = test_dir();
  const fs::path out = make_db(dir / "out.sqlite", {"r0"});
  const fs::path more = make_db(dir / "more.sqlite", {"r0", "r1"});
  const CliResult r = run_cli("merge --update " + out.string() + " " + more.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(run_cli("runs --db " + out.string()).out.find("2 runs"), std::string::npos);
  // Without an output yet, --update creates it (the first Slurm merge).
  const CliResult fresh = run_cli("merge --update " + (dir / "none.sqlite").string() + " " + more.string());
  EXPECT_EQ(fresh.code, 0) << fresh.out;
  EXPECT_NE(run_cli("runs --db " + (dir / "none.sqlite").string()).out.find("2 runs"), std::string::npos);
}

// SIGTERM or SIGINT during a merge removes its temporary database (and its -wal / -shm); the output
// never appears half-written, and the process still ends by that signal.
TEST(Merge, InterruptedMergeLeavesNothing) {
  const fs::path dir = test_dir();
  const fs::path in = dir / "big.sqlite";
  {
    auto store = Store::open(in.string());
    ASSERT_TRUE(store.ok());
    std::vector<SeriesRow> series;
    for (int i = 0; i < 400000; ++i) series.push_back({i * 0.02, "ego", 1.0 * i, 0.0, 0.0, 10.0});
    ASSERT_TRUE(store->write_run(run_record("r0"), result(), series).ok());
  }
  for (const int sig : {SIGTERM, SIGINT}) {
    const fs::path out = dir / "m.sqlite";
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      signal(SIGINT, SIG_DFL);  // a background shell may have left it ignored
      if (!std::freopen("/dev/null", "w", stdout) || !std::freopen("/dev/null", "w", stderr)) _exit(126);
      execl(AUTOCAST_BIN, AUTOCAST_BIN, "merge", out.c_str(), in.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    bool seen = false;
    int status = 0;
    while (!seen) {
      for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find("m.partial") != std::string::npos) seen = true;
      if (!seen && waitpid(pid, &status, WNOHANG) == pid) break;  // finished before we looked
    }
    ASSERT_TRUE(seen) << "the merge finished before its temporary was seen";
    ASSERT_EQ(kill(pid, sig), 0);
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {  // it finished in between: a whole output
      EXPECT_EQ(run_cli("runs --db " + out.string()).code, 0);
      fs::remove(out);
      continue;
    }
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "signal " << sig << ", status " << status;
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  }
}

// --- readers

// A results folder nobody may write to (an archive, a shared cluster folder): every reader works.
// Before, each exited 2 with "cannot read the schema: attempt to write a readonly database".
TEST(Readers, WorkInAReadOnlyFolder) {
  const fs::path dir = test_dir();
  const fs::path ro = dir / "archive";
  fs::create_directories(ro);
  const fs::path db = make_db(ro / "x.sqlite", {"r0", "r1"});
  fs::permissions(db, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                          fs::perms::others_read | fs::perms::others_exec);
  const std::string before = bytes(db);
  const fs::path out = dir / "out";  // writable by nobody
  fs::create_directories(out);
  fs::permissions(out, fs::perms::all);
  for (const std::string& args :
       {"runs --db " + db.string(), "runs --json --db " + db.string(), "report --db " + db.string(),
        "merge " + (out / "m.sqlite").string() + " " + db.string(),
        "export --db " + db.string() + " --run r0 --geojson " + (out / "x.geojson").string()}) {
    const CliResult r = run_as_nobody(args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.out;
    EXPECT_EQ(r.out.find("readonly"), std::string::npos) << args << "\n" << r.out;
  }
  // render gets past the store (its fake run then fails to rebuild, which is not about the folder).
  const CliResult render = run_as_nobody("render --db " + db.string() + " --run r0 --out " + (out / "r.png").string());
  EXPECT_EQ(render.out.find("readonly"), std::string::npos) << render.out;
  EXPECT_EQ(bytes(db), before);
  EXPECT_FALSE(fs::exists(db.string() + "-wal"));
  EXPECT_FALSE(fs::exists(db.string() + "-shm"));
  fs::permissions(ro, fs::perms::owner_all, fs::perm_options::add);
}

// A chmod 444 database in a writable folder: reading it leaves no -wal / -shm behind.
TEST(Readers, LeaveNoSideFilesBesideAReadOnlyDatabase) {
  const fs::path dir = test_dir();
  const fs::path db = make_db(dir / "x.sqlite", {"r0"});
  fs::permissions(db, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  const std::string before = bytes(db);
  for (const std::string& args : {"runs --db " + db.string(), "report --db " + db.string()}) {
    const CliResult r = run_as_nobody(args);
    EXPECT_EQ(r.code, 0) << args << "\n" << r.out;
  }
  EXPECT_EQ(bytes(db), before);
  EXPECT_FALSE(fs::exists(db.string() + "-wal"));
  EXPECT_FALSE(fs::exists(db.string() + "-shm"));
}

// `runs`: one short line per run, labelled by the parameters that differ (before: ~2.5 KB of JSON per
// row, and runs that differ only in delta_s looked the same).
TEST(Runs, OneShortLinePerRunLabelledByWhatDiffers) {
  const fs::path dir = test_dir();
  const fs::path db = make_db(dir / "x.sqlite", {"r0", "r1", "r2"});
  const CliResult r = run_cli("runs --db " + db.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(lines(r.out), 5u) << r.out;  // header, 3 runs, count
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) EXPECT_LT(line.size(), 200u) << line;
  for (const char* label : {"delta_s=0.0\n", "delta_s=0.5\n", "delta_s=1.0\n"})
    EXPECT_NE(r.out.find(label), std::string::npos) << label << " in\n" << r.out;
  EXPECT_EQ(r.out.find("collider_speed_kmh"), std::string::npos) << r.out;  // the same in every run
  // The full parameters stay in --json.
  EXPECT_NE(run_cli("runs --json --db " + db.string()).out.find("radio.parameter_number_59"), std::string::npos);
}

// --- sweep files that say two things, and the banner

fs::path write_file(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

TEST(Sweep, FilesThatSayTwoThingsAreRefused) {
  const fs::path dir = test_dir();
  const std::string db = (dir / "s.sqlite").string();
  const fs::path dup = write_file(dir / "dup.toml", "scenarios = [\"red_light\"]\n[axes]\nmode = [\"single\", \"single\"]\n"
                                                    "delta_s = [0.0, 1.0, 2.0]\n");
  expect_refused(run_cli("sweep " + dup.string() + " --dry-run --db " + db), "axes.mode: 'single' is listed twice");
  const fs::path same = write_file(dir / "same.toml", "scenarios = [\"red_light\"]\n[axes]\ndelta_s = [\"1.0\", 1]\n");
  expect_refused(run_cli("sweep " + same.string() + " --dry-run --db " + db), "are the same configuration");
  const fs::path both = write_file(dir / "both.toml", "scenarios = [\"red_light\"]\n[axes]\nmode = [\"single\", \"autocast\"]\n"
                                                     "[fixed]\nmode = \"none\"\n");
  expect_refused(run_cli("sweep " + both.string() + " --dry-run --db " + db), "fixed.mode: 'mode' is also an axis");
  const fs::path ok = write_file(dir / "ok.toml", "scenarios = [\"red_light\"]\n[axes]\nmode = [\"single\", \"autocast\"]\n");
  expect_refused(run_cli("sweep " + ok.string() + " --set mode=single --dry-run --db " + db), "--set mode=single: 'mode' is an axis");
  EXPECT_FALSE(fs::exists(db));
  const CliResult fine = run_cli("sweep " + ok.string() + " --set delta_s=1 --dry-run --db " + db);
  EXPECT_EQ(fine.code, 0) << fine.out;
  EXPECT_NE(fine.out.find("2 runs, 0 already stored, 2 to run"), std::string::npos) << fine.out;
}

TEST(Sweep, DryRunAnnouncesTheWorkersThatWillRun) {
  const fs::path dir = test_dir();
  const CliResult r = run_cli("sweep " AUTOCAST_SOURCE_DIR "/tools/tests/data/tiny_sweep.toml --jobs 100 --dry-run --db " +
                              (dir / "t.sqlite").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("1 to run with 1 worker "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("100 workers"), std::string::npos) << r.out;
}

}  // namespace
