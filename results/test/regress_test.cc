// Regression compare: a worsened candidate is caught, an identical one passes, configs match
// across program versions, a missing baseline is an error naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <tuple>

#include "results/regress.h"
#include "results/stats.h"
#include "results/test/test_util.h"

namespace autocast::results {
namespace {

using testing_util::sample_result;
using testing_util::sample_run;
using testing_util::temp_path;

StoreContents baseline() {
  StoreContents c;
  const std::pair<const char*, RunResult> rows[] = {
      {"r1", sample_result(Outcome::kSafe, 6.0)},
      {"r2", sample_result(Outcome::kNearMiss, 1.5)},
      {"r3", sample_result(Outcome::kSafe, 8.0)},
  };
  int k = 0;
  for (const auto& [id, res] : rows) {
    RunRecord run = sample_run(id, "left_turn", "autocast", R"({"delta_s": )" + std::to_string(k++) + "}");
    RunResult r = res;
    r.reaction_time_s = 5.0;
    c.runs.push_back(run);
    c.outcomes.push_back({run, r});
  }
  return c;
}

TEST(Regress, IdenticalCandidatePasses) {
  auto rep = compare_stores(baseline(), baseline());
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  EXPECT_FALSE(rep->any_worse());
  EXPECT_EQ(rep->matched, 3);
  EXPECT_TRUE(rep->baseline_only.empty());
  EXPECT_TRUE(rep->candidate_only.empty());
}

// The text is a short table of the pairs whose class moved or that got worse; --json holds every pair.
TEST(Regress, TableShowsClassChangesAndJsonEveryPair) {
  StoreContents cand = baseline();
  cand.outcomes[0].result.outcome = Outcome::kIncomplete;  // safe -> incomplete is worse
  cand.outcomes[1].result.outcome = Outcome::kSafe;        // near_miss -> safe is better
  auto rep = compare_stores(baseline(), cand);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  ASSERT_EQ(rep->rows.size(), 3u);
  EXPECT_EQ(rep->worse.size(), 1u);
  const std::string text = format_regress_text(*rep);
  EXPECT_NE(text.find("left_turn autocast delta_s=0 "), std::string::npos) << text;
  EXPECT_EQ(text.find("seed="), std::string::npos) << "same seeds: the seed does not label\n" << text;
  EXPECT_NE(text.find("noise cannot be told from effect"), std::string::npos) << text;
  EXPECT_NE(text.find("safe -> incomplete"), std::string::npos) << text;
  EXPECT_NE(text.find("WORSE: outcome safe -> incomplete"), std::string::npos) << text;
  EXPECT_NE(text.find("near_miss -> safe"), std::string::npos) << text;
  EXPECT_EQ(text.find("delta_s=2 "), std::string::npos) << "unchanged pairs are left out\n" << text;
  EXPECT_NE(format_regress_text(*rep, true).find("delta_s=2 "), std::string::npos);
  const std::string json = format_regress_json(*rep);
  EXPECT_NE(json.find("\"rows\""), std::string::npos);
  EXPECT_NE(json.find("\"incomplete\""), std::string::npos);
}

// --match: a candidate made with another radio parameter pairs with the baseline on the grid keys.
TEST(Regress, MatchOnNamedKeys) {
  StoreContents cand = baseline();
  for (auto& r : cand.runs) r.params_json = r.params_json.substr(0, r.params_json.size() - 1) + R"(, "radio.rate_mbps": 0.5})";
  for (auto& o : cand.outcomes) o.run.params_json = o.run.params_json.substr(0, o.run.params_json.size() - 1) + R"(, "radio.rate_mbps": 0.5})";
  cand.outcomes[0].result.outcome = Outcome::kCrash;
  cand.outcomes[0].result.closest_distance_m = 0.0;
  for (auto& r : cand.runs) r.run_id = "c-" + r.run_id;
  for (auto& o : cand.outcomes) o.run.run_id = "c-" + o.run.run_id;
  auto all = compare_stores(baseline(), cand);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->matched, 0) << "every parameter: the rate keeps them apart";
  RegressOptions opt;
  opt.match_keys = {"scenario", "mode", "delta_s", "seed"};
  auto rep = compare_stores(baseline(), cand, opt);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  EXPECT_EQ(rep->matched, 3);
  ASSERT_EQ(rep->worse.size(), 1u);
  EXPECT_EQ(rep->worse[0].baseline_run_id, "r1");
  opt.match_keys = {"scenario", "no_such_key"};
  auto bad = compare_stores(baseline(), cand, opt);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("no_such_key"), std::string::npos);
}

// A change that moves behaviour without changing the outcome: reported as a fingerprint change, not
// as worse; runs without a fingerprint (stored before it existed) are not compared.
TEST(Regress, FingerprintChangesAreReportedApart) {
  StoreContents b = baseline(), c = baseline();
  for (std::size_t k = 0; k < b.outcomes.size(); ++k) b.outcomes[k].result.fingerprint = c.outcomes[k].result.fingerprint = "f" + std::to_string(k);
  c.outcomes[1].result.fingerprint = "moved";
  c.outcomes[2].result.fingerprint = "";
  auto rep = compare_stores(b, c);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  EXPECT_FALSE(rep->any_worse());
  EXPECT_EQ(rep->fingerprints_compared, 2);
  ASSERT_EQ(rep->fingerprint_changed.size(), 1u);
  EXPECT_EQ(rep->fingerprint_changed[0].baseline_run_id, "r2");
  const std::string text = format_regress_text(*rep);
  EXPECT_NE(text.find("CHANGED"), std::string::npos) << text;
  EXPECT_NE(text.find("fingerprint f1 -> moved"), std::string::npos) << text;
  EXPECT_NE(text.find("fingerprints: 1 of 2 compared changed"), std::string::npos) << text;
}

struct WorseCase {
  const char* name;
  void (*mutate)(RunResult&);
  bool worse;
  const char* reason;  // substring of the reported reason
};

TEST(Regress, CatchesEachKindOfWorse) {
  const WorseCase cases[] = {
      {"safe to crash", [](RunResult& r) { r.outcome = Outcome::kCrash; r.closest_distance_m = 0.0; }, true, "outcome safe -> crash"},
      {"safe to deadlock", [](RunResult& r) { r.outcome = Outcome::kDeadlock; }, true, "outcome safe -> deadlock"},
      {"closest fell 1 m", [](RunResult& r) { r.closest_distance_m = 5.0; }, true, "closest distance 6.00 m -> 5.00 m"},
      {"closest fell 0.4 m (within tolerance)", [](RunResult& r) { r.closest_distance_m = 5.6; }, false, ""},
      {"reaction fell 1 s", [](RunResult& r) { r.reaction_time_s = 4.0; }, true, "reaction time 5.00 s -> 4.00 s"},
      {"reaction vanished", [](RunResult& r) { r.reaction_time_s.reset(); }, true, "reaction time 5.00 s -> none"},
      {"reaction rose", [](RunResult& r) { r.reaction_time_s = 9.0; }, false, ""},
      {"closest rose", [](RunResult& r) { r.closest_distance_m = 20.0; }, false, ""},
  };
  for (const auto& c : cases) {
    StoreContents cand = baseline();
    c.mutate(cand.outcomes[0].result);
    auto rep = compare_stores(baseline(), cand, RegressOptions{0.5, 0.5, 0.25, {}, {}});
    ASSERT_TRUE(rep.ok());
    ASSERT_EQ(rep->any_worse(), c.worse) << c.name << "\n" << format_regress_text(*rep);
    if (!c.worse) continue;
    ASSERT_EQ(rep->worse.size(), 1u) << c.name;
    EXPECT_EQ(rep->worse[0].baseline_run_id, "r1");
    bool found = false;
    for (const auto& r : rep->worse[0].reasons) found = found || r.find(c.reason) != std::string::npos;
    EXPECT_TRUE(found) << c.name << ": " << format_regress_text(*rep);
  }
}

// Safe -> near miss is the near-miss threshold crossed: worse only when the distance fell beyond the
// tolerance (2.05 m -> 1.98 m is float noise; 2.6 m -> 1.9 m is a regression).
TEST(Regress, NearMissThresholdCrossingWithinToleranceIsNotWorse) {
  for (const auto& [from, to, worse] : {std::tuple{2.05, 1.98, false}, std::tuple{2.6, 1.9, true}}) {
    StoreContents base = baseline(), cand = baseline();
    base.outcomes[0].result.closest_distance_m = from;
    cand.outcomes[0].result.outcome = Outcome::kNearMiss;
    cand.outcomes[0].result.closest_distance_m = to;
    auto rep = compare_stores(base, cand, RegressOptions{0.5, 0.5, 0.25, {}, {}});
    ASSERT_TRUE(rep.ok());
    EXPECT_EQ(rep->any_worse(), worse) << from << " -> " << to << "\n" << format_regress_text(*rep);
  }
}

TEST(Regress, BetterOutcomeIsNotWorse) {
  StoreContents cand = baseline();
  cand.outcomes[1].result.outcome = Outcome::kSafe;  // near miss -> safe
  cand.outcomes[1].result.closest_distance_m = 3.0;
  auto rep = compare_stores(baseline(), cand);
  ASSERT_TRUE(rep.ok());
  EXPECT_FALSE(rep->any_worse()) << format_regress_text(*rep);
}

TEST(Regress, FailedCandidateRunIsWorse) {
  StoreContents cand = baseline();
  cand.runs[2].status = RunStatus::kFailed;
  cand.runs[2].error = "SUMO: net file missing";
  cand.outcomes.pop_back();
  auto rep = compare_stores(baseline(), cand);
  ASSERT_TRUE(rep.ok());
  ASSERT_EQ(rep->worse.size(), 1u);
  EXPECT_NE(rep->worse[0].reasons[0].find("SUMO: net file missing"), std::string::npos);
}

TEST(Regress, MatchesByConfigWhenRunIdsDiffer) {
  // A new program version: new run ids, a program_version key in params, keys in another order.
  StoreContents cand;
  for (const auto& o : baseline().outcomes) {
    RunRecord run = o.run;
    run.run_id = "v2-" + run.run_id;
    run.program_version = "0.2.0";
    run.params_json = R"({"program_version": "0.2.0", )" + run.params_json.substr(1);
    cand.runs.push_back(run);
    cand.outcomes.push_back({run, o.result});
  }
  cand.outcomes[2].result.outcome = Outcome::kCrash;
  // And one config the baseline never ran.
  RunRecord extra = sample_run("new", "left_turn", "autocast", R"({"delta_s": 9})");
  cand.runs.push_back(extra);
  auto rep = compare_stores(baseline(), cand);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  EXPECT_EQ(rep->matched, 3);
  ASSERT_EQ(rep->worse.size(), 1u);
  EXPECT_EQ(rep->worse[0].baseline_run_id, "r3");
  EXPECT_EQ(rep->worse[0].candidate_run_id, "v2-r3");
  EXPECT_EQ(rep->candidate_only.size(), 1u);

  // Another seed is another repetition of the same configuration: paired, one run a side, compared
  // class by class with the seeds in the label.
  StoreContents other = baseline();
  for (auto& r : other.runs) { r.seed = 8; r.run_id += "s8"; }
  for (auto& o : other.outcomes) { o.run.seed = 8; o.run.run_id += "s8"; }
  auto rep2 = compare_stores(baseline(), other);
  ASSERT_TRUE(rep2.ok());
  EXPECT_EQ(rep2->matched, 3);
  EXPECT_FALSE(rep2->statistical);
  EXPECT_TRUE(rep2->baseline_only.empty());
  EXPECT_NE(format_regress_text(*rep2, true).find("delta_s=0 seed=7/8"), std::string::npos) << format_regress_text(*rep2, true);
}

// A parameter added after the baseline was stored: the baseline rows lack it, and its default
// (applied to both sides) lets them match a candidate run that has it at the default, not another value.
TEST(Regress, ParameterDefaultsFillKeysMissingOnOneSide) {
  const auto candidate = [](const std::string& params) {
    StoreContents c;
    for (const auto& o : baseline().outcomes) {
      RunRecord run = o.run;
      run.run_id = "v2-" + run.run_id;  // run ids change with the parameter set
      run.params_json = run.params_json.substr(0, run.params_json.size() - 1) + ", " + params + "}";
      c.runs.push_back(run);
      c.outcomes.push_back({run, o.result});
    }
    return c;
  };
  RegressOptions opt;
  opt.param_defaults = {{"radio.harq_retries", "2"}, {"planner.mode", "\"astar\""}};
  auto at_default = compare_stores(baseline(), candidate(R"("radio": {"harq_retries": 2}, "planner.mode": "astar")"), opt);
  ASSERT_TRUE(at_default.ok()) << at_default.error().message;
  EXPECT_EQ(at_default->matched, 3);
  EXPECT_TRUE(at_default->baseline_only.empty());
  EXPECT_TRUE(at_default->candidate_only.empty());

  for (const char* other : {R"("radio.harq_retries": 3)", R"("planner.mode": "rrt")", R"("radio.harq_retries": 2.5)"}) {
    auto rep = compare_stores(baseline(), candidate(other), opt);
    ASSERT_TRUE(rep.ok()) << rep.error().message;
    EXPECT_EQ(rep->matched, 0) << other;
    EXPECT_EQ(rep->baseline_only.size(), 3u) << other;
    EXPECT_EQ(rep->candidate_only.size(), 3u) << other;
  }
  // Without the defaults the new key alone keeps them apart.
  auto plain = compare_stores(baseline(), candidate(R"("radio.harq_retries": 2)"));
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->matched, 0);
  // A default that is not JSON is an error naming the key.
  opt.param_defaults = {{"planner.mode", "astar"}};
  auto bad = compare_stores(baseline(), baseline(), opt);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("planner.mode"), std::string::npos) << bad.error().message;
}

TEST(Regress, HeaderNamesTheBuildsOfBothSides) {
  StoreContents cand = baseline();
  for (auto& r : cand.runs) r.build = "0123456789ab-dirty";
  cand.runs[0].build = "";  // stored before builds were recorded
  auto rep = compare_stores(baseline(), cand);
  ASSERT_TRUE(rep.ok());
  const std::string text = format_regress_text(*rep);
  EXPECT_EQ(text.find("baseline: build 3f73eb4a1b2c (3 runs)\n"), 0u) << text;
  EXPECT_NE(text.find("\ncandidate: builds 0123456789ab-dirty (2 runs), unknown (1 run)\n"), std::string::npos) << text;
}

TEST(Regress, FilesRoundTripAndMissingBaseline) {
  const std::string a = temp_path("base.sqlite");
  const std::string b = temp_path("cand.sqlite");
  {
    auto sa = Store::open(a);
    auto sb = Store::open(b);
    ASSERT_TRUE(sa.ok() && sb.ok());
    for (const auto& o : baseline().outcomes) {
      ASSERT_TRUE(sa->write_run(o.run, o.result).ok());
      RunResult worse = o.result;
      if (o.run.run_id == "r2") worse.outcome = Outcome::kCrash;
      ASSERT_TRUE(sb->write_run(o.run, worse).ok());
    }
  }
  auto same = regress_files(a, a);
  ASSERT_TRUE(same.ok()) << same.error().message;
  EXPECT_FALSE(same->any_worse());
  auto rep = regress_files(a, b);
  ASSERT_TRUE(rep.ok());
  ASSERT_EQ(rep->worse.size(), 1u);
  EXPECT_NE(format_regress_text(*rep).find("outcome near_miss -> crash"), std::string::npos);

  const std::string missing = temp_path("nope.sqlite");
  auto err = regress_files(missing, b);
  ASSERT_FALSE(err.ok());
  EXPECT_NE(err.error().message.find("baseline"), std::string::npos);
  EXPECT_NE(err.error().message.find(missing), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(missing));
  auto err2 = regress_files(a, missing);
  ASSERT_FALSE(err2.ok());
  EXPECT_NE(err2.error().message.find("candidate"), std::string::npos);
}

// Repetitions: configurations x seeds, each run's class from `classes[config][seed index]`.
StoreContents repeated(const std::vector<std::string>& configs, const std::vector<std::vector<Outcome>>& classes,
                       int first_seed, const std::string& mode = "single", const std::string& scenario = "red_light") {
  StoreContents c;
  for (std::size_t k = 0; k < configs.size(); ++k)
    for (std::size_t i = 0; i < classes[k].size(); ++i) {
      const int seed = first_seed + static_cast<int>(i);
      RunRecord run = sample_run(scenario + mode + configs[k] + "s" + std::to_string(seed), scenario, mode,
                                 R"({"delta_s": )" + configs[k] + R"(, "seed": )" + std::to_string(seed) + "}");
      run.seed = static_cast<std::uint64_t>(seed);
      const Outcome o = classes[k][i];
      RunResult r = sample_result(o, o == Outcome::kCrash ? 0.0 : o == Outcome::kNearMiss ? 1.5 : 6.0);
      c.runs.push_back(run);
      c.outcomes.push_back({run, r});
    }
  return c;
}

StoreContents join(StoreContents a, const StoreContents& b) {
  a.runs.insert(a.runs.end(), b.runs.begin(), b.runs.end());
  a.outcomes.insert(a.outcomes.end(), b.outcomes.begin(), b.outcomes.end());
  return a;
}

constexpr Outcome C = Outcome::kCrash, N = Outcome::kNearMiss, S = Outcome::kSafe;

// A re-draw: other seeds, the classes moved (3 of 5 crashes -> 1 of 5, safe -> near miss) but
// nothing a test can call worse: passes, listing the moves as "changed within noise".
TEST(Regress, RedrawWithRepetitionsIsWithinNoise) {
  const auto base = join(repeated({"-2", "0"}, {{C, C, C, S, S}, {S, S, N, S, S}}, 1),
                         repeated({"-2", "0"}, {{S, S, S, S, S}, {S, S, S, S, S}}, 1, "autocast"));
  const auto cand = join(repeated({"-2", "0"}, {{C, S, S, S, N}, {N, S, N, S, S}}, 101),
                         repeated({"-2", "0"}, {{S, N, S, S, S}, {S, S, S, S, S}}, 101, "autocast"));
  auto rep = compare_stores(base, cand);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  EXPECT_TRUE(rep->statistical);
  EXPECT_EQ(rep->matched, 4);
  EXPECT_EQ(rep->baseline_runs, 20);
  EXPECT_FALSE(rep->any_worse()) << format_regress_text(*rep);
  ASSERT_EQ(rep->configs.size(), 4u);
  ASSERT_EQ(rep->cells.size(), 2u);
  EXPECT_TRUE(rep->configs[0].changed);
  EXPECT_FALSE(rep->configs[3].changed);
  EXPECT_GE(rep->changed_within_noise(), 3);
  const std::string text = format_regress_text(*rep);
  EXPECT_NE(text.find("red_light single delta_s=-2"), std::string::npos) << text;
  EXPECT_NE(text.find("changed within noise"), std::string::npos) << text;
  EXPECT_NE(text.find("crash 3/5->1/5"), std::string::npos) << text;
  EXPECT_EQ(text.find("WORSE"), std::string::npos) << text;
  EXPECT_EQ(text.find("noise cannot be told"), std::string::npos) << text;
  EXPECT_NE(text.find(" 0 worse,"), std::string::npos) << text;
  // Different seeds: no fingerprint pairs.
  EXPECT_EQ(rep->fingerprints_compared, 0);
}

// A real regression: AutoCast crashes in 9 of its 10 runs where it crashed in none. The cell is named
// (p = 6e-5, Holm x 6); the configuration with 5 of 5 alone (p = 1/252) is not enough; single, unchanged, is not.
TEST(Regress, SignificantRiseIsWorseAndNamesTheCells) {
  const auto base = join(repeated({"-2", "0"}, {{C, C, C, S, S}, {S, S, N, S, S}}, 1),
                         repeated({"-2", "0"}, {{S, S, S, S, S}, {S, S, S, S, S}}, 1, "autocast"));
  const auto cand = join(repeated({"-2", "0"}, {{C, C, C, S, S}, {S, S, N, S, S}}, 1),
                         repeated({"-2", "0"}, {{C, C, C, C, C}, {C, C, C, C, S}}, 1, "autocast"));
  auto rep = compare_stores(base, cand);
  ASSERT_TRUE(rep.ok()) << rep.error().message;
  EXPECT_TRUE(rep->any_worse());
  const GroupCompare* autocast = nullptr;
  for (const auto& g : rep->cells)
    if (g.label == "red_light autocast") autocast = &g;
  ASSERT_NE(autocast, nullptr);
  EXPECT_TRUE(autocast->worse);
  EXPECT_EQ(autocast->crash.candidate_events, 9);
  EXPECT_NEAR(autocast->crash.p, fisher_greater(0, 10, 9, 10), 1e-15);
  ASSERT_TRUE(autocast->crash.p_holm);
  EXPECT_LE(*autocast->crash.p_holm, 0.01);
  for (const auto& g : rep->cells) {
    if (g.label == "red_light single") {
      EXPECT_FALSE(g.worse);
    }
  }
  const std::string text = format_regress_text(*rep);
  EXPECT_NE(text.find("red_light autocast"), std::string::npos) << text;
  EXPECT_NE(text.find("WORSE"), std::string::npos) << text;
  // The same seeds on both sides: fingerprints are compared run by run.
  EXPECT_EQ(rep->fingerprints_compared, 0);  // sample runs carry none
  // Holm counts only tests whose margins can reach alpha: unchanged cells with few events stay out.
  EXPECT_GT(rep->left_out, 0);
  EXPECT_EQ(rep->family + rep->left_out, 3 * (4 + 2));
  const std::string json = format_regress_json(*rep);
  EXPECT_NE(json.find("\"p_holm\""), std::string::npos);
  EXPECT_NE(json.find("\"candidate_runs\""), std::string::npos);
}

// A rise in deadlocks is a regression too (safe -> deadlock is worse one run at a time): the
// not-safe rate catches it where the crash rates do not move.
TEST(Regress, DeadlockRiseIsWorse) {
  constexpr Outcome D = Outcome::kDeadlock;
  const auto base = repeated({"-2", "0"}, {{S, S, S, S, S}, {S, S, S, S, S}}, 1, "autocast", "overtaking");
  const auto cand = repeated({"-2", "0"}, {{D, D, D, D, S}, {D, D, D, D, D}}, 1, "autocast", "overtaking");
  auto rep = compare_stores(base, cand);
  ASSERT_TRUE(rep.ok());
  ASSERT_EQ(rep->cells.size(), 1u);
  EXPECT_TRUE(rep->cells[0].worse) << format_regress_text(*rep);
  EXPECT_FALSE(rep->cells[0].crash.worse);
  ASSERT_FALSE(rep->cells[0].reasons.empty());
  EXPECT_EQ(rep->cells[0].reasons[0], "not-safe rate 0/10 -> 9/10");
}

// Holm, not per-test alpha: a rise significant on its own (p = 0.0054 < 0.01) is not worse once
// several tests can reach alpha; at a looser alpha it is.
TEST(Regress, HolmCorrectionOverTheFamily) {
  // Cell: 0/10 -> 6/10 crash (p = C(10,6)/C(20,6) = 0.0054), and a second testable cell.
  const auto base = join(repeated({"-2", "0"}, {{S, S, S, S, S}, {S, S, S, S, S}}, 1, "autocast"),
                         repeated({"-2", "0"}, {{C, C, C, C, C}, {S, S, S, S, S}}, 1));
  const auto cand = join(repeated({"-2", "0"}, {{C, C, C, S, S}, {C, C, C, S, S}}, 1, "autocast"),
                         repeated({"-2", "0"}, {{S, S, S, S, S}, {C, C, C, C, C}}, 1));
  auto rep = compare_stores(base, cand);
  ASSERT_TRUE(rep.ok());
  ASSERT_EQ(rep->cells.size(), 2u);
  EXPECT_EQ(rep->cells[0].label, "red_light single");  // the chapter's mode order, whatever the stored order
  const GroupCompare& cell = rep->cells[1];
  ASSERT_EQ(cell.label, "red_light autocast");
  EXPECT_NEAR(cell.crash.p, 210.0 / 38760.0, 1e-12);
  EXPECT_LT(cell.crash.p, 0.01);
  EXPECT_GT(rep->family, 1);
  EXPECT_FALSE(cell.worse) << format_regress_text(*rep);
  RegressOptions loose;
  loose.alpha = 0.2;
  auto rep2 = compare_stores(base, cand, loose);
  ASSERT_TRUE(rep2.ok());
  EXPECT_TRUE(rep2->cells[1].worse) << format_regress_text(*rep2);
}

// Missing configurations are listed by their short labels; bad alpha and NaN tolerances are errors.
TEST(Regress, MissingConfigurationsAndBadOptions) {
  const auto base = repeated({"-2", "0", "2"}, {{S, S}, {S, S}, {C, S}}, 1);
  const auto cand = repeated({"-2"}, {{S, S}}, 1);
  auto rep = compare_stores(base, cand);
  ASSERT_TRUE(rep.ok());
  EXPECT_EQ(rep->matched, 1);
  ASSERT_EQ(rep->baseline_only.size(), 2u);
  EXPECT_EQ(rep->baseline_only[0], "red_light single delta_s=0");
  const std::string text = format_regress_text(*rep);
  EXPECT_NE(text.find("missing in candidate: red_light single delta_s=2\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("{"), std::string::npos) << "no parameter JSON in the text\n" << text;
  for (double alpha : {0.0, 1.0, -0.5, std::nan("")}) {
    RegressOptions o;
    o.alpha = alpha;
    auto bad = compare_stores(base, cand, o);
    ASSERT_FALSE(bad.ok()) << alpha;
    EXPECT_NE(bad.error().message.find("--alpha"), std::string::npos);
  }
  RegressOptions nan_tol;
  nan_tol.tol_distance_m = std::nan("");
  auto bad = compare_stores(base, cand, nan_tol);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("--tol-distance-m"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace autocast::results
