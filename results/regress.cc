#include "results/regress.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "results/params.h"

namespace autocast::results {
namespace {

struct Entry {
  const RunRecord* run = nullptr;
  const RunResult* result = nullptr;  // null for a failed run
  std::string key;                    // configuration key without the program version
  std::string label;                  // short configuration for the table
  bool used = false;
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

// Parameter keys whose value differs between the runs of one scenario in a store (what tells its runs
// apart; keys a scenario sets for all its runs, and the mode shown anyway, are left out).
Expected<std::vector<std::string>> varying_keys(const StoreContents& c) {
  std::map<std::string, std::map<std::string, std::set<std::string>>> values;  // scenario -> key -> values
  for (const auto& r : c.runs) {
    auto flat = flatten_params(r.params_json);
    if (!flat.ok()) return Error{"run '" + r.run_id + "': " + flat.error().message};
    for (const auto& [k, v] : *flat) values[r.scenario][k].insert(v.text);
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
      e.label += " seed=" + std::to_string(r.seed);
    }
    if (opt.match_keys.empty()) {
      auto params = canonical_params(r.params_json, {"program_version"}, opt.param_defaults);
      if (!params.ok()) return Error{std::string(which) + " run '" + r.run_id + "': " + params.error().message};
      e.key = r.scenario + " " + r.mode + " seed=" + std::to_string(r.seed) + " " + *params;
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

Expected<RegressReport> compare_stores(const StoreContents& baseline, const StoreContents& candidate,
                                       const RegressOptions& options) {
  AC_ASSIGN_OR_RETURN(const auto label_keys, varying_keys(baseline));
  AC_ASSIGN_OR_RETURN(auto base, index(baseline, "baseline", options, label_keys));
  AC_ASSIGN_OR_RETURN(auto cand, index(candidate, "candidate", options, label_keys));
  std::map<std::string, std::size_t> by_id, by_key;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    by_id[cand[i].run->run_id] = i;
    by_key[cand[i].key] = i;  // the latest run of a config wins (runs are in insertion order)
  }
  RegressReport rep;
  rep.baseline_builds = count_builds(baseline.runs);
  rep.candidate_builds = count_builds(candidate.runs);
  for (const Entry& b : base) {
    std::optional<std::size_t> hit;
    if (auto it = by_id.find(b.run->run_id); it != by_id.end() && !cand[it->second].used) hit = it->second;
    if (!hit)
      if (auto it = by_key.find(b.key); it != by_key.end() && !cand[it->second].used) hit = it->second;
    if (!hit) {
      rep.baseline_only.push_back(b.key);
      continue;
    }
    Entry& c = cand[*hit];
    c.used = true;
    ++rep.matched;
    auto why = compare_one(b, c, options);
    RegressRow row{b.label, b.run->run_id, c.run->run_id, {}, {}, !why.empty(), why};
    if (b.result) row.baseline = *b.result;
    if (c.result) row.candidate = *c.result;
    rep.rows.push_back(std::move(row));
    if (!why.empty()) rep.worse.push_back({b.key, b.run->run_id, c.run->run_id, std::move(why)});
    if (b.result && c.result && !b.result->fingerprint.empty() && !c.result->fingerprint.empty()) {
      ++rep.fingerprints_compared;
      if (b.result->fingerprint != c.result->fingerprint)
        rep.fingerprint_changed.push_back({b.key, b.run->run_id, c.run->run_id,
                                           {"fingerprint " + b.result->fingerprint + " -> " + c.result->fingerprint}});
    }
  }
  for (const Entry& c : cand)
    if (!c.used) rep.candidate_only.push_back(c.key);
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

std::string format_regress_text(const RegressReport& rep, bool all_rows) {
  std::ostringstream os;
  os << "baseline: " << format_builds(rep.baseline_builds) << "\n";
  os << "candidate: " << format_builds(rep.candidate_builds) << "\n";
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
  for (const auto& f : rep.fingerprint_changed)
    os << "CHANGED " << f.config << " [" << f.baseline_run_id << "]: " << f.reasons.front() << "\n";
  for (const auto& k : rep.baseline_only) os << "missing in candidate: " << k << "\n";
  for (const auto& k : rep.candidate_only) os << "new in candidate: " << k << "\n";
  os << rep.matched << " matched, " << rep.worse.size() << " worse, " << rep.baseline_only.size()
     << " missing in candidate, " << rep.candidate_only.size() << " new in candidate; fingerprints: "
     << rep.fingerprint_changed.size() << " of " << rep.fingerprints_compared << " compared changed\n";
  return os.str();
}

std::string format_regress_json(const RegressReport& rep) {
  nlohmann::json j;
  j["baseline_builds"] = rep.baseline_builds;
  j["candidate_builds"] = rep.candidate_builds;
  j["matched"] = rep.matched;
  j["worse"] = rep.worse.size();
  j["baseline_only"] = rep.baseline_only;
  j["candidate_only"] = rep.candidate_only;
  j["fingerprints_compared"] = rep.fingerprints_compared;
  j["fingerprints_changed"] = rep.fingerprint_changed.size();
  j["rows"] = nlohmann::json::array();
  for (const auto& r : rep.rows)
    j["rows"].push_back({{"config", r.config}, {"baseline_run_id", r.baseline_run_id},
                         {"candidate_run_id", r.candidate_run_id}, {"baseline", result_json(r.baseline)},
                         {"candidate", result_json(r.candidate)}, {"worse", r.worse}, {"reasons", r.reasons}});
  return j.dump(2) + "\n";
}

}  // namespace autocast::results
