#include "results/regress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "results/params.h"
#include "results/stats.h"

namespace autocast::results {
namespace {

struct Entry {
  const RunRecord* run = nullptr;
  const RunResult* result = nullptr;  // null for a failed run
  std::string key;                    // configuration key without the program version
  std::string label;                  // short configuration for the table
};

// a - b where both may be +inf (no conflict): inf - inf is no change.
double fall(double a, double b) { return std::isinf(a) && std::isinf(b) && a == b ? 0.0 : a - b; }

// 30 and 30.0 are the same value: numbers compare by value, printed in their shortest form.
std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

std::string num(double v, const char* unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f %s", v, unit);
  return buf;
}

// Parameter keys whose value differs between the runs of one scenario in the stores (what tells their
// configurations apart; keys a scenario sets for all its runs, the seed and the mode shown anyway are
// left out). With --match, only match keys label.
Expected<std::vector<std::string>> varying_keys(const std::vector<const StoreContents*>& stores,
                                                const std::vector<std::string>& match_keys) {
  std::map<std::string, std::map<std::string, std::set<std::string>>> values;  // scenario -> key -> values
  for (const StoreContents* c : stores)
    for (const auto& r : c->runs) {
      auto flat = flatten_params(r.params_json);
      if (!flat.ok()) return Error{"run '" + r.run_id + "': " + flat.error().message};
      for (const auto& [k, v] : *flat)
        if (match_keys.empty() || std::find(match_keys.begin(), match_keys.end(), k) != match_keys.end())
          values[r.scenario][k].insert(v.text);
    }
  std::set<std::string> out;
  for (const auto& [scenario, keys] : values)
    for (const auto& [k, vs] : keys)
      if (vs.size() > 1 && k != "program_version" && k != "seed" && k != "mode") out.insert(k);
  return std::vector<std::string>(out.begin(), out.end());
}

Expected<std::vector<Entry>> index(const StoreContents& c, const char* which, const RegressOptions& opt,
                                   const std::vector<std::string>& label_keys) {
  std::map<std::string, const RunResult*> results;
  for (const auto& o : c.outcomes) results[o.run.run_id] = &o.result;
  std::vector<Entry> out;
  for (const auto& r : c.runs) {
    Entry e;
    e.run = &r;
    const auto it = results.find(r.run_id);
    e.result = it == results.end() ? nullptr : it->second;
    {
      auto flat = flatten_params(r.params_json);
      if (!flat.ok()) return Error{std::string(which) + " run '" + r.run_id + "': " + flat.error().message};
      e.label = r.scenario + " " + r.mode;
      for (const std::string& k : label_keys)
        if (auto p = flat->find(k); p != flat->end())
          e.label += " " + k + "=" + (p->second.number ? shortest(*p->second.number) : p->second.text);
      if (std::find(opt.match_keys.begin(), opt.match_keys.end(), "seed") != opt.match_keys.end())
        e.label += " seed=" + std::to_string(r.seed);
    }
    if (opt.match_keys.empty()) {
      // The seed is a repetition of the configuration, not part of it.
      auto key = configuration_key(r.scenario, r.mode, r.params_json, opt.param_defaults);
      if (!key.ok()) return Error{std::string(which) + " run '" + r.run_id + "': " + key.error().message};
      e.key = std::move(*key);
    } else {
      auto flat = flatten_params(r.params_json);
      if (!flat.ok()) return Error{std::string(which) + " run '" + r.run_id + "': " + flat.error().message};
      for (const std::string& k : opt.match_keys) {
        std::string v;
        if (k == "scenario") v = r.scenario;
        else if (k == "mode") v = r.mode;
        else if (k == "seed") v = std::to_string(r.seed);
        else if (auto p = flat->find(k); p != flat->end()) v = p->second.number ? shortest(*p->second.number) : p->second.text;
        else if (auto d = opt.param_defaults.find(k); d != opt.param_defaults.end()) v = d->second;
        else return Error{std::string(which) + " run '" + r.run_id + "': --match key '" + k + "' is not one of its parameters"};
        e.key += (e.key.empty() ? "" : " ") + k + "=" + v;
      }
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<std::string> compare_one(const Entry& b, const Entry& c, const RegressOptions& opt) {
  std::vector<std::string> why;
  if (!b.result) return why;  // a baseline without an outcome cannot get worse
  if (!c.result) {
    why.push_back("candidate run failed: " + (c.run->error.empty() ? std::string("no outcome") : c.run->error));
    return why;
  }
  const RunResult& rb = *b.result;
  const RunResult& rc = *c.result;
  // safe -> near_miss is a distance crossing the near-miss threshold: within the distance tolerance it
  // is noise (e.g. float differences between machines), not a regression. Crash and deadlock always count.
  // The same holds for the near-miss measures: each may fall by its tolerance.
  const bool threshold_only = rb.outcome == Outcome::kSafe && rc.outcome == Outcome::kNearMiss &&
                              fall(rb.closest_in_conflict_m, rc.closest_in_conflict_m) <= opt.tol_distance_m &&
                              fall(rb.min_ttc_s, rc.min_ttc_s) <= opt.tol_ssm_s && fall(rb.pet_s, rc.pet_s) <= opt.tol_ssm_s;
  if (severity(rc.outcome) > severity(rb.outcome) && !threshold_only)
    why.push_back(std::string("outcome ") + outcome_name(rb.outcome) + " -> " + outcome_name(rc.outcome));
  if (std::isfinite(rb.closest_distance_m) && rb.closest_distance_m - rc.closest_distance_m > opt.tol_distance_m)
    why.push_back("closest distance " + num(rb.closest_distance_m, "m") + " -> " + num(rc.closest_distance_m, "m"));
  if (rb.reaction_time_s) {
    if (!rc.reaction_time_s) {
      why.push_back("reaction time " + num(*rb.reaction_time_s, "s") + " -> none");
    } else if (*rb.reaction_time_s - *rc.reaction_time_s > opt.tol_reaction_s) {
      why.push_back("reaction time " + num(*rb.reaction_time_s, "s") + " -> " + num(*rc.reaction_time_s, "s"));
    }
  }
  return why;
}

}  // namespace

bool RegressReport::any_worse() const {
  if (!worse.empty()) return true;
  for (const auto* groups : {&configs, &cells})
    for (const auto& g : *groups)
      if (g.worse) return true;
  return false;
}

int RegressReport::worse_count() const {
  int n = static_cast<int>(worse.size());
  for (const auto* groups : {&configs, &cells})
    for (const auto& g : *groups) n += g.worse;
  return n;
}

int RegressReport::changed_within_noise() const {
  int n = 0;
  for (const auto* groups : {&configs, &cells})
    for (const auto& g : *groups) n += g.changed && !g.worse;
  return n;
}

namespace {

bool is_crash(const RunResult& r) { return r.outcome == Outcome::kCrash; }
bool is_crash_or_near(const RunResult& r) { return r.outcome == Outcome::kCrash || r.outcome == Outcome::kNearMiss; }
// Any class but safe (incomplete, near miss, deadlock, crash): the one-repetition compare calls
// safe -> deadlock worse, so the test must see a rise in deadlocks too.
bool is_not_safe(const RunResult& r) { return r.outcome != Outcome::kSafe; }

// A group's runs on one side: ok runs count in the rates, failed ones are listed apart.
void add_side(const std::vector<const Entry*>& runs, std::vector<std::string>& ids, std::vector<std::optional<RunResult>>& results,
              std::vector<std::uint64_t>& seeds, std::map<std::string, int>& classes) {
  for (const Entry* e : runs) {
    ids.push_back(e->run->run_id);
    seeds.push_back(e->run->seed);
    results.push_back(e->result ? std::optional<RunResult>(*e->result) : std::nullopt);
    ++classes[e->result ? outcome_name(e->result->outcome) : "failed"];
  }
}

RateTest rate_test(const GroupCompare& g, bool (*event)(const RunResult&)) {
  RateTest t;
  for (const auto& r : g.baseline)
    if (r) {
      ++t.baseline_runs;
      t.baseline_events += event(*r);
    }
  for (const auto& r : g.candidate)
    if (r) {
      ++t.candidate_runs;
      t.candidate_events += event(*r);
    }
  t.p = fisher_greater(t.baseline_events, t.baseline_runs, t.candidate_events, t.candidate_runs);
  return t;
}

std::string rate_text(const RateTest& t) {
  return std::to_string(t.baseline_events) + "/" + std::to_string(t.baseline_runs) + " -> " +
         std::to_string(t.candidate_events) + "/" + std::to_string(t.candidate_runs);
}

}  // namespace

Expected<RegressReport> compare_stores(const StoreContents& baseline, const StoreContents& candidate,
                                       const RegressOptions& options) {
  if (!(options.alpha > 0.0 && options.alpha < 1.0))
    return Error{"--alpha = " + shortest(options.alpha) + ": expected a number in (0, 1), e.g. 0.01"};
  for (const auto& [name, v] : {std::pair{"--tol-distance-m", options.tol_distance_m}, std::pair{"--tol-reaction-s", options.tol_reaction_s},
                                std::pair{"--tol-ssm-s", options.tol_ssm_s}})
    if (!std::isfinite(v) || v < 0.0) return Error{std::string(name) + " = " + shortest(v) + ": expected a finite number >= 0"};
  AC_ASSIGN_OR_RETURN(const auto label_keys, varying_keys({&baseline, &candidate}, options.match_keys));
  AC_ASSIGN_OR_RETURN(auto base, index(baseline, "baseline", options, label_keys));
  AC_ASSIGN_OR_RETURN(auto cand, index(candidate, "candidate", options, label_keys));
  RegressReport rep;
  rep.alpha = options.alpha;
  rep.baseline_builds = count_builds(baseline.runs);
  rep.candidate_builds = count_builds(candidate.runs);

  // Configurations in first-seen order, each with its repetitions (one per seed, the latest wins).
  struct Config {
    std::string key, label, scenario, mode;
    std::map<std::uint64_t, const Entry*> by_seed;
  };
  const auto group = [](const std::vector<Entry>& entries) {
    std::vector<Config> out;
    std::map<std::string, std::size_t> at;
    for (const Entry& e : entries) {
      auto [it, fresh] = at.emplace(e.key, out.size());
      if (fresh) out.push_back({e.key, e.label, e.run->scenario, e.run->mode, {}});
      out[it->second].by_seed[e.run->seed] = &e;
    }
    return out;
  };
  const std::vector<Config> bconf = group(base), cconf = group(cand);
  std::map<std::string, std::size_t> cand_at;
  for (std::size_t i = 0; i < cconf.size(); ++i) cand_at[cconf[i].key] = i;
  std::vector<bool> cand_used(cconf.size(), false);
  std::vector<std::pair<const Config*, const Config*>> pairs;
  for (const Config& b : bconf) {
    const auto it = cand_at.find(b.key);
    if (it == cand_at.end()) {
      rep.baseline_only.push_back(b.label);
      continue;
    }
    cand_used[it->second] = true;
    pairs.push_back({&b, &cconf[it->second]});
  }
  for (std::size_t i = 0; i < cconf.size(); ++i)
    if (!cand_used[i]) rep.candidate_only.push_back(cconf[i].label);
  rep.matched = static_cast<int>(pairs.size());
  rep.statistical = false;
  for (const auto& [b, c] : pairs) {
    rep.baseline_runs += static_cast<int>(b->by_seed.size());
    rep.candidate_runs += static_cast<int>(c->by_seed.size());
    if (b->by_seed.size() > 1 || c->by_seed.size() > 1) rep.statistical = true;
  }

  // Fingerprints are compared run by run where both sides ran the same seed of a configuration.
  for (const auto& [b, c] : pairs)
    for (const auto& [seed, be] : b->by_seed) {
      const auto ce = c->by_seed.find(seed);
      if (ce == c->by_seed.end() || !be->result || !ce->second->result) continue;
      if (be->result->fingerprint.empty() || ce->second->result->fingerprint.empty()) continue;
      ++rep.fingerprints_compared;
      if (be->result->fingerprint != ce->second->result->fingerprint)
        rep.fingerprint_changed.push_back({b->label + (b->by_seed.size() > 1 || rep.statistical ? " seed=" + std::to_string(seed) : ""),
                                           be->run->run_id, ce->second->run->run_id,
                                           {"fingerprint " + be->result->fingerprint + " -> " + ce->second->result->fingerprint}});
    }

  if (!rep.statistical) {
    // One run per side: noise cannot be told from effect; the runs are compared class by class.
    for (const auto& [b, c] : pairs) {
      const Entry& be = *b->by_seed.begin()->second;
      const Entry& ce = *c->by_seed.begin()->second;
      auto why = compare_one(be, ce, options);
      RegressRow row{be.label + (be.run->seed == ce.run->seed ? "" : " seed=" + std::to_string(be.run->seed) + "/" + std::to_string(ce.run->seed)),
                     be.run->run_id, ce.run->run_id, {}, {}, !why.empty(), why};
      if (be.result) row.baseline = *be.result;
      if (ce.result) row.candidate = *ce.result;
      rep.rows.push_back(std::move(row));
      if (!why.empty()) rep.worse.push_back({be.label, be.run->run_id, ce.run->run_id, std::move(why)});
    }
    return rep;
  }

  // Repetitions: per configuration, and per scenario x mode over its matched configurations, in the
  // tables' order (scenario, mode as the chapter, label), not the order parallel workers stored them.
  const auto mode_rank = [](const std::string& m) {
    static const char* const kOrder[] = {"none", "single", "autocast", "oracle"};
    for (int i = 0; i < 4; ++i)
      if (m == kOrder[i]) return i;
    return 4;
  };
  std::stable_sort(pairs.begin(), pairs.end(), [&](const auto& x, const auto& y) {
    return std::tuple(x.first->scenario, mode_rank(x.first->mode), x.first->label) <
           std::tuple(y.first->scenario, mode_rank(y.first->mode), y.first->label);
  });
  std::map<std::pair<std::string, std::string>, std::size_t> cell_at;
  std::vector<std::pair<std::vector<const Entry*>, std::vector<const Entry*>>> cell_runs;
  for (const auto& [b, c] : pairs) {
    GroupCompare g;
    g.label = b->label;
    g.key = b->key;
    std::vector<const Entry*> bs, cs;
    for (const auto& [seed, e] : b->by_seed) bs.push_back(e);
    for (const auto& [seed, e] : c->by_seed) cs.push_back(e);
    add_side(bs, g.baseline_run_ids, g.baseline, g.baseline_seeds, g.baseline_classes);
    add_side(cs, g.candidate_run_ids, g.candidate, g.candidate_seeds, g.candidate_classes);
    rep.configs.push_back(std::move(g));
    auto [it, fresh] = cell_at.emplace(std::pair{b->scenario, b->mode}, cell_runs.size());
    if (fresh) {
      cell_runs.emplace_back();
      GroupCompare cell;
      cell.label = b->scenario + " " + b->mode;
      rep.cells.push_back(std::move(cell));
    }
    auto& cr = cell_runs[it->second];
    cr.first.insert(cr.first.end(), bs.begin(), bs.end());
    cr.second.insert(cr.second.end(), cs.begin(), cs.end());
  }
  for (std::size_t i = 0; i < rep.cells.size(); ++i) {
    GroupCompare& g = rep.cells[i];
    add_side(cell_runs[i].first, g.baseline_run_ids, g.baseline, g.baseline_seeds, g.baseline_classes);
    add_side(cell_runs[i].second, g.candidate_run_ids, g.candidate, g.candidate_seeds, g.candidate_classes);
  }
  // The family: every rate of every group whose margins can reach alpha at all. A test that cannot
  // (e.g. no crash on either side) is never significant; counting it would only weaken the others
  // (Tarone 1990). Fisher's exact test, not Barnard's: conditional on the margins its null
  // distribution does not depend on the unknown common rate, so the false-alarm rate stays at or
  // below alpha with 5 runs a side, where asymptotic tests are invalid; Barnard's is more powerful
  // but maximises over a nuisance rate and is not exact for pooled cells either. Pooling a cell over
  // its configurations (rates differ between them) makes it conservative, not liberal.
  std::vector<RateTest*> family;
  for (auto* groups : {&rep.configs, &rep.cells})
    for (auto& g : *groups) {
      g.crash = rate_test(g, is_crash);
      g.crash_or_near_miss = rate_test(g, is_crash_or_near);
      g.not_safe = rate_test(g, is_not_safe);
      for (RateTest* t : {&g.crash, &g.crash_or_near_miss, &g.not_safe}) {
        if (fisher_greater_min(t->baseline_events, t->baseline_runs, t->candidate_events, t->candidate_runs) <= options.alpha)
          family.push_back(t);
        else
          ++rep.left_out;
      }
    }
  std::vector<double> ps;
  for (const RateTest* t : family) ps.push_back(t->p);
  const auto adjusted = holm_adjust(ps);
  for (std::size_t i = 0; i < family.size(); ++i) {
    family[i]->p_holm = adjusted[i];
    family[i]->worse = adjusted[i] <= options.alpha;
  }
  rep.family = static_cast<int>(family.size());
  for (auto* groups : {&rep.configs, &rep.cells})
    for (auto& g : *groups) {
      const auto share = [](const std::map<std::string, int>& classes, int n) {
        std::map<std::string, double> out;
        for (const auto& [k, v] : classes) out[k] = static_cast<double>(v) / n;
        return out;
      };
      g.changed = share(g.baseline_classes, static_cast<int>(g.baseline.size())) !=
                  share(g.candidate_classes, static_cast<int>(g.candidate.size()));
      if (g.crash.worse) g.reasons.push_back("crash rate " + rate_text(g.crash));
      if (g.crash_or_near_miss.worse) g.reasons.push_back("crash-or-near-miss rate " + rate_text(g.crash_or_near_miss));
      if (g.not_safe.worse) g.reasons.push_back("not-safe rate " + rate_text(g.not_safe));
      const auto failed = [](const std::map<std::string, int>& classes) {
        const auto it = classes.find("failed");
        return it == classes.end() ? 0 : it->second;
      };
      if (failed(g.candidate_classes) > failed(g.baseline_classes))
        g.reasons.push_back(std::to_string(failed(g.candidate_classes)) + " candidate runs failed");
      g.worse = !g.reasons.empty();
    }
  // Power at the first Holm step (the one a single real regression has to pass): from a crash rate
  // of 0, what rate the fewest runs per side of a configuration / a cell detect with 80% chance.
  const auto fewest = [](const std::vector<GroupCompare>& groups) {
    int n = 0;
    for (const auto& g : groups) {
      const int m = std::min(g.crash.baseline_runs, g.crash.candidate_runs);
      n = n == 0 ? m : std::min(n, m);
    }
    return n;
  };
  rep.runs_per_config = fewest(rep.configs);
  rep.runs_per_cell = fewest(rep.cells);
  const double level = options.alpha / std::max(1, rep.family);
  if (rep.runs_per_config > 0) rep.detectable_config = smallest_detected_rate(0.0, rep.runs_per_config, level);
  if (rep.runs_per_cell > 0) rep.detectable_cell = smallest_detected_rate(0.0, rep.runs_per_cell, level);
  return rep;
}

Expected<RegressReport> regress_files(const std::string& baseline_path, const std::string& candidate_path,
                                      const RegressOptions& options) {
  auto b = Store::open(baseline_path, Store::Mode::kReadOnly);
  if (!b.ok()) return Error{"baseline: " + b.error().message};
  auto c = Store::open(candidate_path, Store::Mode::kReadOnly);
  if (!c.ok()) return Error{"candidate: " + c.error().message};
  AC_ASSIGN_OR_RETURN(const auto bc, load_contents(*b));
  AC_ASSIGN_OR_RETURN(const auto cc, load_contents(*c));
  return compare_stores(bc, cc, options);
}

namespace {

std::string measure(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string change(const std::optional<RunResult>& b, const std::optional<RunResult>& c, double RunResult::*field) {
  const auto side = [&](const std::optional<RunResult>& r) { return r ? measure((*r).*field, 2) : std::string("?"); };
  const std::string from = side(b), to = side(c);
  return from == to ? from : from + " -> " + to;
}

std::string pad_to(std::string s, std::size_t w) {
  if (s.size() < w) s.append(w - s.size(), ' ');
  return s;
}

nlohmann::json result_json(const std::optional<RunResult>& r) {
  if (!r) return nullptr;
  const auto num = [](double v) -> nlohmann::json { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  const auto opt = [](const std::optional<double>& v) -> nlohmann::json { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  return {{"outcome", outcome_name(r->outcome)},      {"closest_distance_m", num(r->closest_distance_m)},
          {"closest_in_conflict_m", num(r->closest_in_conflict_m)}, {"min_ttc_s", num(r->min_ttc_s)},
          {"pet_s", num(r->pet_s)},                   {"max_drac_mps2", r->max_drac_mps2},
          {"crash_time_s", opt(r->crash_time_s)},     {"reaction_time_s", opt(r->reaction_time_s)},
          {"reward_ratio", opt(r->reward_ratio)},     {"fingerprint", r->fingerprint}};
}

}  // namespace

namespace {

std::string p_text(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, p < 0.001 ? "%.1e" : "%.3f", p);
  return buf;
}

// "crash 0/10->8/10 p=3.6e-04 holm=0.004"; counts only when the test is left out of the family
// (its margins cannot reach alpha, so its p says nothing).
std::string test_cell(const char* name, const RateTest& t) {
  std::string out = std::string(name) + " " + std::to_string(t.baseline_events) + "/" + std::to_string(t.baseline_runs) + "->" +
                    std::to_string(t.candidate_events) + "/" + std::to_string(t.candidate_runs);
  if (t.p_holm) out += " p=" + p_text(t.p) + " holm=" + p_text(*t.p_holm);
  return out;
}

std::string failed_note(const GroupCompare& g) {
  const auto count = [](const std::map<std::string, int>& c) {
    const auto it = c.find("failed");
    return it == c.end() ? 0 : it->second;
  };
  const int b = count(g.baseline_classes), c = count(g.candidate_classes);
  return b || c ? " failed " + std::to_string(b) + " -> " + std::to_string(c) : std::string();
}

void group_lines(std::ostringstream& os, const std::vector<GroupCompare>& groups) {
  std::size_t width = 0;
  for (const auto& g : groups) width = std::max(width, g.label.size());
  for (const auto& g : groups) {
    os << "  " << pad_to(g.label, width + 2) << pad_to(test_cell("crash", g.crash), 38)
       << pad_to(test_cell("crash|near", g.crash_or_near_miss), 43) << pad_to(test_cell("not-safe", g.not_safe), 41)
       << " " << (g.worse ? "WORSE" : g.changed ? "changed within noise" : "same") << failed_note(g) << "\n";
  }
}

}  // namespace

std::string format_regress_text(const RegressReport& rep, bool all_rows) {
  std::ostringstream os;
  os << "baseline: " << format_builds(rep.baseline_builds) << "\n";
  os << "candidate: " << format_builds(rep.candidate_builds) << "\n";
  if (rep.statistical) {
    os << "repetitions: " << rep.baseline_runs << " baseline and " << rep.candidate_runs << " candidate runs of "
       << rep.matched << " configurations; one-sided Fisher exact tests of a rise in the crash, the crash-or-near-miss "
       << "and the not-safe rate, Holm-corrected over " << rep.family << " tests at alpha " << shortest(rep.alpha) << " ("
       << rep.left_out << " that cannot reach it left out); distance and reaction tolerances apply to one-repetition "
          "compares only\n";
    os << "per configuration (baseline->candidate events/runs; p and Holm-adjusted p where the test can reach alpha):\n";
    group_lines(os, rep.configs);
    os << "per scenario x mode:\n";
    group_lines(os, rep.cells);
    const auto rate = [](const std::optional<double>& r) { return r ? shortest(100.0 * *r) + "%" : std::string("none up to 100%"); };
    os << "power: a crash rate rising from 0 is flagged with 80% chance at the first Holm step (alpha/" << std::max(1, rep.family)
       << ") from " << rate(rep.detectable_config) << " in a configuration (" << rep.runs_per_config << " runs a side), from "
       << rate(rep.detectable_cell) << " in a scenario x mode (" << rep.runs_per_cell << " runs a side)\n";
  } else {
    if (!rep.rows.empty())
      os << "one repetition per side: noise cannot be told from effect (run with --repeat N for a test); runs compared class by class\n";
    std::vector<const RegressRow*> shown;
    std::size_t width = std::string("configuration").size();
    for (const auto& r : rep.rows) {
      const bool moved = !r.baseline || !r.candidate || r.baseline->outcome != r.candidate->outcome;
      if (!all_rows && !moved && !r.worse) continue;
      shown.push_back(&r);
      width = std::max(width, r.config.size());
    }
    if (!shown.empty()) {
      os << pad_to("configuration", width + 2) << pad_to("class", 26) << pad_to("min TTC s", 16) << pad_to("PET s", 16)
         << pad_to("in-conflict m", 16) << "worse\n";
      for (const RegressRow* r : shown) {
        const auto cls = [](const std::optional<RunResult>& x) { return x ? std::string(outcome_name(x->outcome)) : std::string("failed"); };
        const std::string from = cls(r->baseline), to = cls(r->candidate);
        os << pad_to(r->config, width + 2) << pad_to(from == to ? from : from + " -> " + to, 26)
           << pad_to(change(r->baseline, r->candidate, &RunResult::min_ttc_s), 16)
           << pad_to(change(r->baseline, r->candidate, &RunResult::pet_s), 16)
           << pad_to(change(r->baseline, r->candidate, &RunResult::closest_in_conflict_m), 16);
        if (r->worse) {
          os << "WORSE:";
          for (std::size_t i = 0; i < r->reasons.size(); ++i) os << (i ? ";" : "") << " " << r->reasons[i];
        }
        os << "\n";
      }
    }
  }
  for (const auto& f : rep.fingerprint_changed)
    os << "CHANGED " << f.config << " [" << f.baseline_run_id << "]: " << f.reasons.front() << "\n";
  for (const auto& k : rep.baseline_only) os << "missing in candidate: " << k << "\n";
  for (const auto& k : rep.candidate_only) os << "new in candidate: " << k << "\n";
  os << rep.matched << " matched, " << rep.worse_count() << " worse, ";
  if (rep.statistical) os << rep.changed_within_noise() << " changed within noise, ";
  os << rep.baseline_only.size() << " missing in candidate, " << rep.candidate_only.size()
     << " new in candidate; fingerprints: " << rep.fingerprint_changed.size() << " of " << rep.fingerprints_compared
     << " compared changed\n";
  return os.str();
}

namespace {

nlohmann::json test_json(const RateTest& t) {
  return {{"baseline_events", t.baseline_events}, {"baseline_runs", t.baseline_runs},
          {"candidate_events", t.candidate_events}, {"candidate_runs", t.candidate_runs},
          {"p", t.p}, {"p_holm", t.p_holm ? nlohmann::json(*t.p_holm) : nlohmann::json(nullptr)}, {"worse", t.worse}};
}

nlohmann::json group_json(const GroupCompare& g, bool with_runs) {
  nlohmann::json j = {{"label", g.label}, {"baseline_classes", g.baseline_classes}, {"candidate_classes", g.candidate_classes},
                      {"crash", test_json(g.crash)}, {"crash_or_near_miss", test_json(g.crash_or_near_miss)}, {"not_safe", test_json(g.not_safe)},
                      {"worse", g.worse}, {"changed", g.changed}, {"reasons", g.reasons}};
  if (!with_runs) return j;
  j["key"] = g.key;
  const auto side = [](const std::vector<std::string>& ids, const std::vector<std::uint64_t>& seeds,
                       const std::vector<std::optional<RunResult>>& results) {
    nlohmann::json a = nlohmann::json::array();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      nlohmann::json r = {{"run_id", ids[i]}, {"seed", seeds[i]}};
      r["result"] = result_json(results[i]);
      a.push_back(std::move(r));
    }
    return a;
  };
  j["baseline_runs"] = side(g.baseline_run_ids, g.baseline_seeds, g.baseline);
  j["candidate_runs"] = side(g.candidate_run_ids, g.candidate_seeds, g.candidate);
  return j;
}

}  // namespace

std::string format_regress_json(const RegressReport& rep) {
  nlohmann::json j;
  j["baseline_builds"] = rep.baseline_builds;
  j["candidate_builds"] = rep.candidate_builds;
  j["statistical"] = rep.statistical;
  j["alpha"] = rep.alpha;
  j["family"] = rep.family;
  j["left_out"] = rep.left_out;
  j["matched"] = rep.matched;
  j["baseline_run_count"] = rep.baseline_runs;
  j["candidate_run_count"] = rep.candidate_runs;
  j["worse"] = rep.worse_count();
  j["changed_within_noise"] = rep.changed_within_noise();
  j["baseline_only"] = rep.baseline_only;
  j["candidate_only"] = rep.candidate_only;
  j["fingerprints_compared"] = rep.fingerprints_compared;
  j["fingerprints_changed"] = rep.fingerprint_changed.size();
  j["fingerprint_changes"] = nlohmann::json::array();
  for (const auto& f : rep.fingerprint_changed)
    j["fingerprint_changes"].push_back({{"config", f.config}, {"baseline_run_id", f.baseline_run_id},
                                        {"candidate_run_id", f.candidate_run_id}, {"reasons", f.reasons}});
  j["configs"] = nlohmann::json::array();
  for (const auto& g : rep.configs) j["configs"].push_back(group_json(g, true));
  j["cells"] = nlohmann::json::array();
  for (const auto& g : rep.cells) j["cells"].push_back(group_json(g, false));
  const auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  j["detectable_crash_rate_config"] = opt(rep.detectable_config);
  j["detectable_crash_rate_cell"] = opt(rep.detectable_cell);
  j["rows"] = nlohmann::json::array();
  for (const auto& r : rep.rows)
    j["rows"].push_back({{"config", r.config}, {"baseline_run_id", r.baseline_run_id},
                         {"candidate_run_id", r.candidate_run_id}, {"baseline", result_json(r.baseline)},
                         {"candidate", result_json(r.candidate)}, {"worse", r.worse}, {"reasons", r.reasons}});
  return j.dump(2) + "\n";
}

}  // namespace autocast::results
