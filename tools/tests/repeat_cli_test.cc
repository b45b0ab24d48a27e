// Repetitions end to end: `sweep --repeat/--seed-offset`, `report --by/--json` with intervals, and
// `regress` testing rates over repetitions (exit 1 only on a significant worsening or missing
// configurations), with bad input answered by one line and exit 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "results/store.h"
#include "tools/tests/cli_runner.h"

namespace {
namespace fs = std::filesystem;
using autocast::results::Outcome;
using autocast::results::RunRecord;
using autocast::results::RunResult;
using autocast::results::Store;
using Result = autocast::test::CliResult;

Result run(const std::string& args) { return autocast::test::run_cli(args); }
std::string temp(const std::string& name) { return autocast::test::fresh_temp_path("autocast_repeat_cli_test", name).string(); }
int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// A store of red_light {single, autocast} x delta_s {-2, 0} x seeds first..first+4, each run's class
// from classes[mode][delta][repetition].
constexpr Outcome C = Outcome::kCrash, N = Outcome::kNearMiss, S = Outcome::kSafe;
using Classes = std::vector<std::vector<std::vector<Outcome>>>;
std::string store(const std::string& name, const Classes& classes, int first, std::size_t deltas = 2) {
  const std::string path = temp(name);
  auto st = Store::open(path);
  EXPECT_TRUE(st.ok());
  const char* modes[] = {"single", "autocast"};
  const char* delta[] = {"-2", "0"};
  for (int m = 0; m < 2; ++m)
    for (std::size_t d = 0; d < deltas; ++d)
      for (int i = 0; i < 5; ++i) {
        RunRecord r;
        r.scenario = "red_light";
        r.mode = modes[m];
        r.seed = static_cast<std::uint64_t>(first + i);
        r.params_json = std::string(R"({"collider_speed_kmh": 30, "delta_s": )") + delta[d] + R"(, "mode": ")" + modes[m] +
                        R"(", "seed": )" + std::to_string(r.seed) + "}";
        r.run_id = r.mode + delta[d] + "-" + std::to_string(r.seed);
        r.program_version = "0.1.0";
        r.build = "test";
        RunResult res;
        res.outcome = classes[m][d][i];
        res.closest_distance_m = res.outcome == C ? 0.0 : res.outcome == N ? 1.5 : 6.0;
        if (res.outcome == C) res.crash_time_s = 5.0;
        EXPECT_TRUE(st->write_run(r, res).ok());
      }
  return path;
}

const Classes kBase = {{{C, C, C, S, S}, {S, N, S, S, S}}, {{S, S, S, S, S}, {S, S, S, S, S}}};
const Classes kRedraw = {{{C, S, C, S, N}, {S, S, N, N, S}}, {{S, N, S, S, S}, {S, S, S, S, S}}};
const Classes kDegraded = {{{C, C, C, S, S}, {S, N, S, S, S}}, {{C, C, C, C, C}, {C, C, C, C, S}}};

TEST(RepeatCli, RegressPassesARedrawAndFailsARealRegressionNamingTheCell) {
  const std::string base = store("base.sqlite", kBase, 1), redraw = store("redraw.sqlite", kRedraw, 101),
                    bad = store("degraded.sqlite", kDegraded, 1);
  const Result ok = run("regress --baseline " + base + " --candidate " + redraw);
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("changed within noise"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("4 matched, 0 worse,"), std::string::npos) << ok.out;
  const Result worse = run("regress --baseline " + base + " --candidate " + bad);
  EXPECT_EQ(worse.code, 1) << worse.out;
  bool named = false;
  for (std::size_t at = worse.out.find("red_light autocast"); at != std::string::npos; at = worse.out.find("red_light autocast", at + 1)) {
    const std::string line = worse.out.substr(at, worse.out.find('\n', at) - at);
    named = named || line.find("WORSE") != std::string::npos;
  }
  EXPECT_TRUE(named) << worse.out;
  // --json: full rows with both sides' runs.
  const Result json = run("regress --json --baseline " + base + " --candidate " + bad);
  EXPECT_EQ(json.code, 1);
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_TRUE(j["statistical"].get<bool>());
  ASSERT_EQ(j["configs"].size(), 4u);
  EXPECT_EQ(j["configs"][0]["baseline_runs"].size(), 5u);
  EXPECT_TRUE(j["configs"][0]["crash"].contains("p_holm"));
}

// Issue 36: a candidate lacking configurations fails unless --allow-missing; the text is one short
// line per configuration (no parameter JSON).
TEST(RepeatCli, RegressFailsOnMissingConfigurationsUnlessAllowed) {
  const std::string base = store("base_m.sqlite", kBase, 1), part = store("part.sqlite", kBase, 1, 1);
  const Result r = run("regress --baseline " + base + " --candidate " + part);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("2 of 4 baseline configurations missing in the candidate (--allow-missing"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("missing in candidate: red_light single delta_s=0\n"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("{"), std::string::npos) << r.out;
  const Result allowed = run("regress --allow-missing --baseline " + base + " --candidate " + part);
  EXPECT_EQ(allowed.code, 0) << allowed.out;
}

TEST(RepeatCli, ReportPrintsIntervalsAndJson) {
  const std::string base = store("base_r.sqlite", kBase, 1);
  const Result text = run("report --db " + base);
  EXPECT_EQ(text.code, 0) << text.out;
  EXPECT_NE(text.out.find("95% Wilson interval"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("Class distribution per configuration"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("repetitions per configuration at the observed shares"), std::string::npos) << text.out;
  const Result json = run("report --json --by mode,delta_s --db " + base);
  ASSERT_EQ(json.code, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  ASSERT_EQ(j["groups"].size(), 4u);
  for (const auto& g : j["groups"])
    for (const char* cls : {"crash", "near_miss", "deadlock", "incomplete", "safe"})
      for (const char* f : {"share", "ci95_low", "ci95_high", "n"}) EXPECT_TRUE(g["classes"][cls].contains(f)) << g.dump();
  EXPECT_EQ(j["groups"][0]["mode"], "single");
  EXPECT_EQ(j["groups"][0]["delta_s"], "-2");
  EXPECT_EQ(j["groups"][0]["classes"]["crash"]["n"], 5);
}

struct Bad {
  std::string args, part;
};

TEST(RepeatCli, BadInputIsOneLineAndExitTwo) {
  const std::string base = store("base_b.sqlite", kBase, 1);
  const std::string db = temp("never.sqlite");
  const std::vector<Bad> cases = {
      {"sweep " AUTOCAST_SOURCE_DIR "/tools/tests/data/tiny_sweep.toml --repeat 0 --db " + db, "--repeat = 0: expected an integer >= 1"},
      {"sweep " AUTOCAST_SOURCE_DIR "/tools/tests/data/tiny_sweep.toml --repeat 2 --seed-offset -1 --db " + db,
       "--seed-offset = -1: expected an integer >= 0"},
      {"regress --alpha 0 --baseline " + base + " --candidate " + base, "--alpha = 0"},
      {"regress --alpha 1.5 --baseline " + base + " --candidate " + base, "expected a number in (0, 1)"},
      {"regress --tol-distance-m=nan --baseline " + base + " --candidate " + base, "--tol-distance-m = nan: expected a finite number"},
      {"report --by warp --db " + base, "--by warp: unknown key"},
  };
  for (const auto& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.part), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(lines(r.out), 1) << c.args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(db));
}

// --repeat 2 runs each configuration with seeds 1 and 2 (two run ids); --seed-offset moves the set.
TEST(RepeatCli, SweepRepeatStoresOneRunPerSeed) {
  const std::string db = temp("repeat.sqlite");
  const std::string sweep = AUTOCAST_SOURCE_DIR "/tools/tests/data/tiny_sweep.toml";
  const Result dry = run("sweep " + sweep + " --repeat 3 --seed-offset 10 --dry-run --db " + db);
  EXPECT_EQ(dry.code, 0) << dry.out;
  EXPECT_NE(dry.out.find("3 runs"), std::string::npos) << dry.out;
  const Result r = run("sweep " + sweep + " --repeat 2 --db " + db);
  ASSERT_EQ(r.code, 0) << r.out;
  auto st = Store::open(db, Store::Mode::kReadOnly);
  ASSERT_TRUE(st.ok());
  auto runs = st->list_runs();
  ASSERT_TRUE(runs.ok());
  ASSERT_EQ(runs->size(), 2u);
  std::vector<std::uint64_t> seeds = {(*runs)[0].seed, (*runs)[1].seed};
  std::sort(seeds.begin(), seeds.end());
  EXPECT_EQ(seeds, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_NE((*runs)[0].run_id, (*runs)[1].run_id);
  const Result report = run("report --db " + db);
  EXPECT_NE(report.out.find("red_light none"), std::string::npos) << report.out;
}

}  // namespace

// `runs` keeps the repetitions of a configuration together, by seed, and `runs --per-config` gives
// one line (or JSON object) per configuration with its seeds and class counts.
TEST(RepeatCli, RunsGroupsTheRepetitionsOfAConfiguration) {
  const std::string db = store("runs.sqlite", kBase, 1);
  const Result per = run("runs --per-config --db " + db);
  ASSERT_EQ(per.code, 0) << per.out;
  EXPECT_EQ(lines(per.out), 6) << per.out;  // header, 4 configurations, count
  EXPECT_NE(per.out.find("20 runs in 4 configurations (5 repetitions each)"), std::string::npos) << per.out;
  const auto line_with = [&](const std::string& text, const std::string& needle) {
    const std::size_t at = text.find(needle);
    return at == std::string::npos ? std::string() : text.substr(text.rfind('\n', at) + 1, text.find('\n', at) - text.rfind('\n', at) - 1);
  };
  const std::string single_m2 = line_with(per.out, "crash 3 safe 2");
  EXPECT_NE(single_m2.find("single"), std::string::npos) << per.out;
  EXPECT_NE(single_m2.find("1-5"), std::string::npos) << single_m2;
  EXPECT_NE(single_m2.find("delta_s=-2"), std::string::npos) << single_m2;
  EXPECT_NE(line_with(per.out, "near_miss 1 safe 4").find("delta_s=0"), std::string::npos) << per.out;

  const Result js = run("runs --per-config --json --db " + db);
  ASSERT_EQ(js.code, 0) << js.out;
  const auto j = nlohmann::json::parse(js.out);
  ASSERT_EQ(j.size(), 4u);
  for (const auto& c : j) {
    EXPECT_EQ(c["repetitions"], 5);
    EXPECT_EQ(c["seeds"], nlohmann::json({1, 2, 3, 4, 5}));
    EXPECT_FALSE(c["params"].contains("seed"));
    int total = 0;
    for (const auto& [name, n] : c["classes"].items()) total += n.get<int>();
    EXPECT_EQ(total, 5);
  }
  EXPECT_EQ(j[0]["classes"], nlohmann::json({{"crash", 3}, {"safe", 2}}));

  // The plain listing: the five seeds of each configuration in a row, 1 to 5.
  const Result all = run("runs --db " + db);
  ASSERT_EQ(all.code, 0) << all.out;
  std::vector<std::string> ids;
  std::istringstream in(all.out);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line) && line.find(" runs in ") == std::string::npos) ids.push_back(line.substr(0, line.find(' ')));
  ASSERT_EQ(ids.size(), 20u) << all.out;
  for (std::size_t k = 0; k < ids.size(); ++k) EXPECT_EQ(ids[k].substr(ids[k].rfind('-') + 1), std::to_string(k % 5 + 1)) << all.out;
  EXPECT_EQ(ids[0].substr(0, ids[0].rfind('-')), ids[4].substr(0, ids[4].rfind('-')));
}
