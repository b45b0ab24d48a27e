// A run is what was simulated (issue 35): its id covers the content of every input file, a crash
// inside SUMO ends one run with one line and a stored failure, and sweeps say what failed.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <string>

#include "tools/tests/cli_runner.h"

namespace {
namespace fs = std::filesystem;

using Result = autocast::test::CliResult;
Result run(const std::string& args) { return autocast::test::run_cli(args); }

const fs::path kJunction = fs::path(AUTOCAST_SOURCE_DIR) / "sim/test/data/junction";

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// A fresh folder under the test's temp dir.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "autocast_run_identity_test" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A copy of the junction configuration in `dir`; `edit` may change its route file.
fs::path junction_copy(const fs::path& dir, const std::string& route_from = "", const std::string& route_to = "") {
  fs::create_directories(dir);
  for (const char* f : {"junction.sumocfg", "junction.net.xml"}) fs::copy_file(kJunction / f, dir / f);
  std::string routes = read(kJunction / "junction.rou.xml");
  if (!route_from.empty()) {
    const auto at = routes.find(route_from);
    EXPECT_NE(at, std::string::npos) << route_from;
    if (at != std::string::npos) routes.replace(at, route_from.size(), route_to);
  }
  write(dir / "junction.rou.xml", routes);
  return dir / "junction.sumocfg";
}

// The same configuration with two <connection> elements of its network replaced by <co/>: libsumo
// 1.15 dereferences null while loading it (MSEdge::recalcCache), which kills the process.
fs::path crashing_copy(const fs::path& dir) {
  const fs::path cfg = junction_copy(dir);
  std::string net = read(dir / "junction.net.xml");
  for (int n = 0; n < 2; ++n) {
    const auto at = net.find("<connection ");
    EXPECT_NE(at, std::string::npos);
    net.replace(at, net.find("/>", at) + 2 - at, "<co/>");
  }
  write(dir / "junction.net.xml", net);
  return cfg;
}

std::string json_field(const std::string& out, const std::string& key) {
  const std::regex re("\"" + key + "\":\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(out, m, re) ? m[1].str() : "";
}

int line_count(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// A shell command's output (sqlite3, to look into a store as a user would).
std::string shell(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}

std::string sqlite(const fs::path& db, const std::string& sql) {
  return shell("sqlite3 '" + db.string() + "' \"" + sql + "\"");
}

constexpr const char* kQuick = " --set timeout_s=20 --json";

TEST(RunIdentity, SameFileNameOtherContentIsAnotherRunAndTheSameFilesElsewhereTheSameRun) {
  const fs::path root = fresh_dir("two_folders");
  const fs::path a = junction_copy(root / "a");
  // b's east-west flow departs twice as often: another simulation under the same file names.
  const fs::path b = junction_copy(root / "b", "from=\"EC\" to=\"CW\" begin=\"0\" end=\"3600\" vehsPerHour=\"600\"", "from=\"EC\" to=\"CW\" begin=\"0\" end=\"3600\" vehsPerHour=\"1200\"");
  const fs::path c = junction_copy(root / "c");  // a's files, another folder
  const fs::path db = root / "r.sqlite";
  const Result ra = run("run --sumocfg " + a.string() + kQuick + " --db " + db.string());
  const Result rb = run("run --sumocfg " + b.string() + kQuick + " --db " + db.string());
  const Result rc = run("run --sumocfg " + c.string() + kQuick + " --db " + db.string());
  ASSERT_EQ(ra.code, 0) << ra.out;
  ASSERT_EQ(rb.code, 0) << rb.out;
  ASSERT_EQ(rc.code, 0) << rc.out;
  EXPECT_NE(json_field(ra.out, "run_id"), json_field(rb.out, "run_id"));
  EXPECT_EQ(json_field(ra.out, "run_id"), json_field(rc.out, "run_id"));
  EXPECT_EQ(json_field(ra.out, "scenario"), "sumocfg:a/junction.sumocfg");
  EXPECT_EQ(json_field(rb.out, "scenario"), "sumocfg:b/junction.sumocfg");
  EXPECT_EQ(sqlite(db, "SELECT COUNT(*) FROM runs"), "2\n");
  // Each row names what it read: the configuration, the net and the route file, each with a digest.
  const std::string inputs = sqlite(db, "SELECT inputs_json FROM runs WHERE scenario = 'sumocfg:b/junction.sumocfg'");
  EXPECT_NE(inputs.find("\"role\":\"route\""), std::string::npos) << inputs;
  EXPECT_NE(inputs.find((root / "b" / "junction.rou.xml").string()), std::string::npos) << inputs;
  EXPECT_EQ(sqlite(db, "SELECT COUNT(*) FROM runs, json_each(runs.inputs_json) WHERE length(json_each.value ->> 'digest') = 32"),
            "6\n");
}

TEST(RunIdentity, ASweepOverTwoSameNamedConfigurationsStoresBothAndSaysWhenInputsChanged) {
  const fs::path root = fresh_dir("sweep_two");
  junction_copy(root / "a");
  junction_copy(root / "b", "from=\"EC\" to=\"CW\" begin=\"0\" end=\"3600\" vehsPerHour=\"600\"", "from=\"EC\" to=\"CW\" begin=\"0\" end=\"3600\" vehsPerHour=\"1200\"");
  write(root / "two.toml",
        "name = \"two\"\nscenarios = [\"a/junction.sumocfg\", \"b/junction.sumocfg\"]\n[axes]\nmode = [\"none\"]\n"
        "[fixed]\ntimeout_s = 20\n");
  const fs::path db = root / "s.sqlite";
  const Result s1 = run("sweep " + (root / "two.toml").string() + " --db " + db.string());
  ASSERT_EQ(s1.code, 0) << s1.out;
  EXPECT_EQ(sqlite(db, "SELECT COUNT(*) FROM runs WHERE status = 'ok'"), "2\n");
  // b's routes change: its configuration is stored with other inputs, so it runs again, and says so.
  write(root / "b" / "junction.rou.xml", read(root / "b" / "junction.rou.xml") + "\n<!-- edited -->\n");
  const Result s2 = run("sweep " + (root / "two.toml").string() + " --db " + db.string());
  ASSERT_EQ(s2.code, 0) << s2.out;
  EXPECT_NE(s2.out.find("2 runs, 1 already stored, 1 to run"), std::string::npos) << s2.out;
  EXPECT_NE(s2.out.find("1 configurations are stored with other input files"), std::string::npos) << s2.out;
  EXPECT_EQ(sqlite(db, "SELECT COUNT(*) FROM runs"), "3\n");
  // The same files twice in one sweep (a copy of a's folder) are one run, announced as such.
  junction_copy(root / "c");
  write(root / "dup.toml",
        "name = \"dup\"\nscenarios = [\"a/junction.sumocfg\", \"c/junction.sumocfg\"]\n[axes]\nmode = [\"none\"]\n"
        "[fixed]\ntimeout_s = 20\n");
  const Result s3 = run("sweep " + (root / "dup.toml").string() + " --db " + db.string());
  ASSERT_EQ(s3.code, 0) << s3.out;
  EXPECT_NE(s3.out.find("is run 0 again (same parameters and input contents): it runs once"), std::string::npos) << s3.out;
  EXPECT_NE(s3.out.find("1 runs, 1 already stored, 0 to run"), std::string::npos) << s3.out;
}

TEST(RunCrash, ASegfaultInsideSumoIsOneLineExitOneAndAStoredFailure) {
  const fs::path root = fresh_dir("crash");
  const fs::path cfg = crashing_copy(root / "bad");
  const fs::path db = root / "r.sqlite";
  const Result r = run("run --sumocfg " + cfg.string() + " --db " + db.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(line_count(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("SUMO crashed (SIGSEGV) while loading " + cfg.string()), std::string::npos) << r.out;
  // SUMO's own validation names the element, the file, the line and the column.
  EXPECT_NE(r.out.find("no declaration found for element 'co' (" + (root / "bad" / "junction.net.xml").string() + ", line "),
            std::string::npos)
      << r.out;
  EXPECT_EQ(sqlite(db, "SELECT status, scenario FROM runs"), "failed|sumocfg:bad/junction.sumocfg\n");
  // Without --db nothing is written anywhere, and the message is the same.
  const Result bare = run("run --sumocfg " + cfg.string());
  EXPECT_EQ(bare.code, 1) << bare.out;
  EXPECT_EQ(line_count(bare.out), 1) << bare.out;
}

TEST(RunCrash, BadInputFoundWhileLoadingLeavesNoDatabase) {
  const fs::path root = fresh_dir("bad_input");
  const fs::path cfg = junction_copy(root / "x");
  write(root / "x" / "junction.rou.xml", "<routes><vehicle id=\"v\" depart=\"0\"><route edges=\"nowhere\"/></vehicle></routes>\n");
  const fs::path db = root / "r.sqlite";
  const Result r = run("run --sumocfg " + cfg.string() + " --db " + db.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(line_count(r.out), 1) << r.out;
  EXPECT_FALSE(fs::exists(db)) << r.out;
}

TEST(SweepFailures, ACrashingAndAValidConfigurationStoreBothExitOneAndResume) {
  const fs::path root = fresh_dir("sweep_crash");
  junction_copy(root / "good");
  crashing_copy(root / "bad");
  write(root / "mixed.toml",
        "name = \"mixed\"\nscenarios = [\"bad/junction.sumocfg\", \"good/junction.sumocfg\"]\n[axes]\nmode = [\"none\"]\n"
        "[fixed]\ntimeout_s = 20\n");
  const fs::path db = root / "s.sqlite";
  const std::string sweep = "sweep " + (root / "mixed.toml").string() + " --db " + db.string();
  const Result s1 = run(sweep + " --jobs 2");
  EXPECT_EQ(s1.code, 1) << s1.out;
  EXPECT_NE(s1.out.find("SUMO crashed (SIGSEGV) while loading"), std::string::npos) << s1.out;
  EXPECT_NE(s1.out.find("1 run failed"), std::string::npos) << s1.out;
  EXPECT_EQ(sqlite(db, "SELECT scenario, status FROM runs ORDER BY scenario"),
            "sumocfg:bad/junction.sumocfg|failed\nsumocfg:good/junction.sumocfg|ok\n");
  EXPECT_NE(sqlite(db, "SELECT error FROM runs WHERE status = 'failed'").find("no declaration found for element 'co'"),
            std::string::npos);
  // runs --failed lists just that run, with its error.
  const Result listed = run("runs --db " + db.string() + " --failed");
  EXPECT_EQ(listed.code, 0) << listed.out;
  EXPECT_NE(listed.out.find("bad/junction.sumocfg"), std::string::npos) << listed.out;
  EXPECT_EQ(listed.out.find("good/junction.sumocfg"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("SIGSEGV"), std::string::npos) << listed.out;
  // A resume retries the failed run (and fails again), unless told to keep it.
  const Result s2 = run(sweep);
  EXPECT_EQ(s2.code, 1) << s2.out;
  EXPECT_NE(s2.out.find("2 runs, 1 already stored, 1 to run"), std::string::npos) << s2.out;
  EXPECT_NE(s2.out.find("1 runs stored as failed run again"), std::string::npos) << s2.out;
  const Result s3 = run(sweep + " --keep-failed");
  EXPECT_EQ(s3.code, 0) << s3.out;
  EXPECT_NE(s3.out.find("2 runs, 2 already stored, 0 to run"), std::string::npos) << s3.out;
  // Mended (its network is good's again), bad is good's run: stored already, so nothing fails.
  fs::copy_file(kJunction / "junction.net.xml", root / "bad" / "junction.net.xml", fs::copy_options::overwrite_existing);
  const Result s4 = run(sweep);
  EXPECT_EQ(s4.code, 0) << s4.out;
  EXPECT_NE(s4.out.find("run 1 (" + (root / "good" / "junction.sumocfg").string() + ") is run 0 again"), std::string::npos) << s4.out;
  EXPECT_NE(s4.out.find("1 runs, 1 already stored, 0 to run"), std::string::npos) << s4.out;
}

}  // namespace
