#include "results/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "results/params.h"

namespace autocast::results {
namespace {

// Modes in the order the chapter presents them; unknown modes sort after, alphabetically.
int mode_rank(const std::string& m) {
  // The standard's CPM between own sensors and AutoCast, so the three sit side by side.
  static const char* const kOrder[] = {"none", "single", "cpm", "autocast", "oracle"};
  for (int i = 0; i < 5; ++i)
    if (m == kOrder[i]) return i;
  return 5;
}

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
std::string fmt(const std::optional<double>& v, int digits) { return v ? fmt(*v, digits) : std::string(); }
std::string pct(double f) { return fmt(100.0 * f, 1) + "%"; }
// Shortest exact form of a study value (0.25, 3.6, 20), not rounded to a fixed number of digits.
std::string fmt_value(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string pad(const std::string& s, std::size_t w, bool left = true) {
  if (s.size() >= w) return s;
  return left ? s + std::string(w - s.size(), ' ') : std::string(w - s.size(), ' ') + s;
}

struct Acc {
  int n = 0;
  double sum = 0.0;
  std::optional<double> min, max;
  std::vector<double> values;
  void add(double v) {
    values.push_back(v);
    ++n;
    sum += v;
    min = min ? std::min(*min, v) : v;
    max = max ? std::max(*max, v) : v;
  }
  std::optional<double> mean() const { return n ? std::optional<double>(sum / n) : std::nullopt; }
};

}  // namespace

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

Expected<std::string> find_python(const std::string& module, const std::string& preferred) {
  std::vector<std::string> candidates;
  if (!preferred.empty()) {
    candidates.push_back(preferred);
  } else {
    if (const char* env = std::getenv("AUTOCAST_PYTHON"); env && *env) candidates.push_back(env);
    candidates.push_back("python3");
    candidates.push_back("/usr/bin/python3");
  }
  const std::string code = module.empty() ? std::string("pass") : "import " + module;
  for (const auto& c : candidates) {
    const std::string probe = shell_quote(c) + " -c " + shell_quote(code) + " >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return c;
  }
  std::string tried;
  for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c;
  const std::string package = module.empty() ? "python3" : "python3-" + module;
  return Error{"no python" + (module.empty() ? std::string() : " with " + module) + " found (tried " + tried +
               "; install " + package + " or set AUTOCAST_PYTHON)"};
}

Expected<StoreContents> load_contents(const Store& store) {
  AC_ASSIGN_OR_RETURN(auto runs, store.list_runs());
  AC_ASSIGN_OR_RETURN(auto outcomes, store.load_outcomes());
  return StoreContents{std::move(runs), std::move(outcomes)};
}

std::string build_label(const std::string& build) { return build.empty() ? "unknown" : build; }

std::map<std::string, int> count_builds(const std::vector<RunRecord>& runs) {
  std::map<std::string, int> out;
  for (const auto& r : runs) ++out[build_label(r.build)];
  return out;
}

std::string format_builds(const std::map<std::string, int>& builds) {
  if (builds.empty()) return "no runs";
  std::string out = builds.size() == 1 ? "build " : "builds ";
  bool first = true;
  for (const auto& [build, n] : builds) {
    if (!first) out += ", ";
    first = false;
    out += build + " (" + std::to_string(n) + (n == 1 ? " run)" : " runs)");
  }
  return out;
}

std::optional<double> AttackRow::detection_rate() const {
  if (decisions.malicious == 0) return std::nullopt;
  return static_cast<double>(decisions.malicious_rejected) / static_cast<double>(decisions.malicious);
}
std::optional<double> AttackRow::false_rejection() const {
  if (decisions.honest == 0) return std::nullopt;
  return static_cast<double>(decisions.honest_rejected) / static_cast<double>(decisions.honest);
}

namespace {

void count_outcome(OutcomeCounts& c, Outcome o) {
  ++c.runs;
  switch (o) {
    case Outcome::kCrash: ++c.crash; break;
    case Outcome::kNearMiss: ++c.near_miss; break;
    case Outcome::kDeadlock: ++c.deadlock; break;
    case Outcome::kSafe: ++c.safe; break;
    case Outcome::kIncomplete: ++c.incomplete; break;
  }
}

void build_rate_mac(const StoreContents& contents, const std::vector<std::map<std::string, ParamValue>>& params,
                    const std::map<std::string, std::set<std::string>>& radio_values, Report& rep) {
  const auto rates = radio_values.find("radio.rate_mbps");
  if (rates == radio_values.end() || rates->second.size() < 2) return;
  using RKey = std::tuple<std::string, int, std::string, std::string, double>;  // scenario, mode rank, mode, mac, rate
  std::map<RKey, RateMacPoint> groups;
  for (std::size_t i = 0; i < contents.outcomes.size(); ++i) {
    const auto rate = params[i].find("radio.rate_mbps");
    const auto mac = params[i].find("radio.mac");
    if (rate == params[i].end() || !rate->second.number || mac == params[i].end()) continue;
    const auto& row = contents.outcomes[i];
    RateMacPoint& p = groups[{row.run.scenario, mode_rank(row.run.mode), row.run.mode, mac->second.text, *rate->second.number}];
    p.scenario = row.run.scenario;
    p.mode = row.run.mode;
    p.mac = mac->second.text;
    p.rate_mbps = *rate->second.number;
    ++p.runs;
    if (row.result.outcome == Outcome::kCrash) ++p.crashes;
    if (row.result.outcome == Outcome::kNearMiss) ++p.near_misses;
  }
  for (const auto& [k, p] : groups) rep.rate_mac.push_back(p);
  // Each scenario x mode x mac is a run of rows sorted by rate: walk it from its highest rate down
  // while no run crashed.
  const auto same = [](const RateMacPoint& x, const RateMacPoint& y) {
    return x.scenario == y.scenario && x.mode == y.mode && x.mac == y.mac;
  };
  for (std::size_t begin = 0, end = 0; begin < rep.rate_mac.size(); begin = end) {
    while (end < rep.rate_mac.size() && same(rep.rate_mac[end], rep.rate_mac[begin])) ++end;
    ZeroCrashRate z{rep.rate_mac[begin].scenario, rep.rate_mac[begin].mode, rep.rate_mac[begin].mac, std::nullopt};
    for (std::size_t k = end; k > begin && rep.rate_mac[k - 1].crashes == 0; --k) z.rate_mbps = rep.rate_mac[k - 1].rate_mbps;
    rep.zero_crash.push_back(z);
  }
}

void build_attack_rows(const StoreContents& contents, const std::vector<std::map<std::string, ParamValue>>& params,
                       Report& rep) {
  using AKey = std::tuple<std::string, bool, int, std::string>;  // kind, defence, "all" last, scenario
  std::map<AKey, AttackRow> rows;
  bool any = false;
  for (std::size_t i = 0; i < contents.outcomes.size(); ++i) {
    const auto& row = contents.outcomes[i];
    const auto kind_it = params[i].find("attack.kind");
    const auto def_it = params[i].find("defense.plausibility");
    const std::string kind = kind_it == params[i].end() ? "none" : kind_it->second.text;
    const bool defense = def_it != params[i].end() && def_it->second.text == "true";
    any = any || kind != "none" || defense;
    for (const std::string& scenario : {row.run.scenario, std::string("all")}) {
      AttackRow& a = rows[{kind, defense, scenario == "all" ? 1 : 0, scenario}];
      a.kind = kind;
      a.defense = defense;
      a.scenario = scenario;
      OutcomeCounts& c = a.outcomes;
      c.builds.insert(build_label(row.run.build));
      count_outcome(c, row.result.outcome);
      if (const auto& d = row.result.defense) {
        a.decisions.malicious += d->malicious;
        a.decisions.malicious_rejected += d->malicious_rejected;
        a.decisions.honest += d->honest;
        a.decisions.honest_rejected += d->honest_rejected;
      }
    }
  }
  if (!any) return;
  for (auto& [k, a] : rows) rep.attacks.push_back(std::move(a));
}

void build_awareness_rows(const StoreContents& contents, const std::vector<std::map<std::string, ParamValue>>& params,
                          Report& rep) {
  std::map<std::tuple<std::string, int, std::string, double, double>, AwarenessRow> rows;
  for (std::size_t i = 0; i < contents.outcomes.size(); ++i) {
    const auto& row = contents.outcomes[i];
    const auto& a = row.result.awareness_ratio;
    if (!a) continue;
    const auto pen = params[i].find("penetration");
    const double penetration = pen != params[i].end() && pen->second.number ? *pen->second.number : 1.0;
    AwarenessRow& r = rows[{row.run.scenario, mode_rank(row.run.mode), row.run.mode, penetration, a->radius_m}];
    r.scenario = row.run.scenario;
    r.mode = row.run.mode;
    r.penetration = penetration;
    r.radius_m = a->radius_m;
    r.own_mean += a->own;  // sums here, means below
    r.combined_mean += a->combined;
    ++r.runs;
    if (const auto& cp = row.result.collective_perception) {
      ++r.cp_runs;
      r.aoi_mean_ms += cp->aoi_mean_ms;
      r.cbr_mean += cp->cbr_mean;
      r.objects_per_vehicle_s += cp->objects_per_vehicle_s();
      r.conflicts += static_cast<double>(cp->conflicts);
      for (const auto& b : cp->prr) {
        auto it = std::find_if(r.prr.begin(), r.prr.end(), [&](const PrrDistanceBin& x) { return x.lo_m == b.lo_m && x.hi_m == b.hi_m; });
        if (it == r.prr.end()) r.prr.push_back(b);
        else {
          it->intended += b.intended;
          it->received += b.received;
        }
      }
    }
    if (const auto& f = row.result.cpm) {
      ++r.cpm_runs;
      r.cpm_messages_per_vehicle_s += f->messages_per_vehicle_s();
      r.cpm_objects_per_message += f->objects_per_message();
      r.cpm_bytes_per_vehicle_s += f->bytes_per_vehicle_s();
      if (r.cpm_objects_histogram.size() < f->objects_histogram.size()) r.cpm_objects_histogram.resize(f->objects_histogram.size(), 0);
      for (std::size_t k = 0; k < f->objects_histogram.size(); ++k) r.cpm_objects_histogram[k] += f->objects_histogram[k];
    }
  }
  for (auto& [k, r] : rows) {
    if (r.cpm_runs > 0)
      for (double* v : {&r.cpm_messages_per_vehicle_s, &r.cpm_objects_per_message, &r.cpm_bytes_per_vehicle_s}) *v /= r.cpm_runs;
    r.own_mean /= r.runs;
    r.combined_mean /= r.runs;
    if (r.cp_runs > 0)
      for (double* v : {&r.aoi_mean_ms, &r.cbr_mean, &r.objects_per_vehicle_s, &r.conflicts}) *v /= r.cp_runs;
    std::sort(r.prr.begin(), r.prr.end(), [](const PrrDistanceBin& a, const PrrDistanceBin& b) { return a.lo_m < b.lo_m; });
    rep.awareness.push_back(std::move(r));
  }
}

}  // namespace

double OutcomeCounts::fraction(Outcome o) const {
  if (runs == 0) return 0.0;
  int k = 0;
  switch (o) {
    case Outcome::kCrash: k = crash; break;
    case Outcome::kNearMiss: k = near_miss; break;
    case Outcome::kDeadlock: k = deadlock; break;
    case Outcome::kIncomplete: k = incomplete; break;
    case Outcome::kSafe: k = safe; break;
  }
  return static_cast<double>(k) / runs;
}

namespace {

constexpr Outcome kClassOrder[] = {Outcome::kCrash, Outcome::kNearMiss, Outcome::kDeadlock, Outcome::kIncomplete, Outcome::kSafe};

std::string shortest_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

// The value of a grouping key for one run: scenario, mode, seed, or a parameter (its default when
// the run's parameters lack it, "-" when there is none).
std::string key_value(const RunRecord& run, const std::map<std::string, ParamValue>& params, const std::string& key,
                      const std::map<std::string, std::string>& defaults) {
  if (key == "scenario") return run.scenario;
  if (key == "mode") return run.mode;
  if (key == "seed") return std::to_string(run.seed);
  if (const auto it = params.find(key); it != params.end())
    return it->second.number && it->second.text != "true" && it->second.text != "false" ? shortest_number(*it->second.number) : it->second.text;
  if (const auto d = defaults.find(key); d != defaults.end()) {
    const auto j = nlohmann::json::parse(d->second, nullptr, false);
    if (j.is_string()) return j.get<std::string>();
    if (j.is_number()) return shortest_number(j.get<double>());
    return d->second;
  }
  return "-";
}

// Sorts values as the tables show them: modes in the chapter's order, numbers numerically.
std::tuple<int, double, std::string> sort_key(const std::string& key, const std::string& value) {
  if (key == "mode") return {mode_rank(value), 0.0, value};
  char* end = nullptr;
  const double d = std::strtod(value.c_str(), &end);
  if (!value.empty() && end && *end == '\0') return {0, d, value};
  return {1, 0.0, value};
}

void build_shares(const StoreContents& contents, const std::vector<std::map<std::string, ParamValue>>& params,
                  const ReportGrouping& grouping, Report& rep) {
  rep.by = grouping.by.empty() ? std::vector<std::string>{"scenario", "mode"} : grouping.by;
  // Configurations: scenario, mode and every parameter but the seed (a repetition) and the version.
  std::vector<std::string> config_of(contents.outcomes.size());
  std::map<std::string, std::map<std::string, std::set<std::string>>> values;  // scenario -> key -> values
  for (std::size_t i = 0; i < contents.outcomes.size(); ++i) {
    const auto& run = contents.outcomes[i].run;
    auto key = configuration_key(run.scenario, run.mode, run.params_json);
    config_of[i] = key ? *key : run.scenario + " " + run.mode + " " + run.params_json;
    for (const auto& [k, v] : params[i]) values[run.scenario][k].insert(v.text);
  }
  std::set<std::string> label_keys;
  for (const auto& [scenario, keys] : values)
    for (const auto& [k, vs] : keys)
      if (vs.size() > 1 && k != "program_version" && k != "seed" && k != "mode") label_keys.insert(k);

  using GKey = std::vector<std::tuple<int, double, std::string>>;
  struct Acc {
    GroupShares g;
    std::set<std::string> configs;
    std::map<Outcome, int> counts;
  };
  std::map<GKey, Acc> groups;
  using CKey = std::tuple<std::string, int, std::string, std::string>;  // scenario, mode rank, label, config key
  std::map<CKey, ConfigDistribution> configs;
  for (std::size_t i = 0; i < contents.outcomes.size(); ++i) {
    const auto& row = contents.outcomes[i];
    GKey key;
    std::vector<std::pair<std::string, std::string>> kv;
    for (const auto& k : rep.by) {
      const std::string v = key_value(row.run, params[i], k, grouping.param_defaults);
      key.push_back(sort_key(k, v));
      kv.emplace_back(k, v);
    }
    Acc& a = groups[key];
    a.g.keys = kv;
    ++a.g.runs;
    a.configs.insert(config_of[i]);
    ++a.counts[row.result.outcome];

    std::string label = row.run.scenario + " " + row.run.mode;
    for (const auto& k : label_keys)
      if (const auto it = params[i].find(k); it != params[i].end()) label += " " + k + "=" + key_value(row.run, params[i], k, {});
    ConfigDistribution& d = configs[{row.run.scenario, mode_rank(row.run.mode), label, config_of[i]}];
    d.label = label;
    ++d.runs;
    ++d.classes[outcome_name(row.result.outcome)];
  }
  std::map<int, int> reps_count;  // runs per configuration -> configurations
  for (auto& [k, d] : configs) {
    rep.max_repetitions = std::max(rep.max_repetitions, d.runs);
    ++reps_count[d.runs];
    rep.configs.push_back(std::move(d));
  }
  int typical = 0, most = 0;
  for (const auto& [r, n] : reps_count)
    if (n > most) most = n, typical = r;
  for (auto& [k, a] : groups) {
    a.g.configurations = static_cast<int>(a.configs.size());
    for (Outcome o : kClassOrder) {
      ClassShare c;
      c.outcome = outcome_name(o);
      c.k = a.counts[o];
      c.n = a.g.runs;
      c.share = c.n ? static_cast<double>(c.k) / c.n : 0.0;
      c.ci95 = wilson_interval(c.k, c.n);
      a.g.classes.push_back(c);
    }
    rep.groups.push_back(std::move(a.g));
  }
  // The widest interval now, and the repetitions that bring every interval under +-5 points at the
  // observed shares (a group of c configurations gains c runs per repetition).
  if (rep.groups.empty()) return;
  RepetitionNeed need;
  need.repetitions = typical;
  need.needed = 0;
  need.half_width = -1.0;
  for (const auto& g : rep.groups)
    for (const auto& c : g.classes) {
      const double half = (c.ci95.high - c.ci95.low) / 2;
      if (half > need.half_width) {
        need.half_width = half;
        need.outcome = c.outcome;
        need.group.clear();
        for (const auto& [k, v] : g.keys) need.group += (need.group.empty() ? "" : " ") + v;
      }
      const auto runs = runs_for_half_width(c.share, need.target);
      if (!runs) need.needed.reset();
      else if (need.needed)
        need.needed = std::max(*need.needed, (*runs + g.configurations - 1) / std::max(1, g.configurations));
    }
  rep.repetition_need = need;
}

}  // namespace

Expected<Report> build_report(const StoreContents& contents, const ReportGrouping& grouping) {
  Report rep;
  rep.runs_total = static_cast<int>(contents.runs.size());
  for (const auto& r : contents.runs)
    if (r.status == RunStatus::kFailed) ++rep.runs_failed;
  rep.builds = count_builds(contents.runs);

  using Key = std::tuple<std::string, int, std::string>;  // scenario, mode rank, mode
  auto key_of = [](const RunRecord& r) { return Key{r.scenario, mode_rank(r.mode), r.mode}; };

  std::map<Key, OutcomeCounts> counts;
  struct SpeedAcc {
    Acc reaction, closest, ttc, pet;
  };
  std::map<std::pair<Key, double>, SpeedAcc> speed;
  std::vector<std::map<std::string, ParamValue>> params;
  params.reserve(contents.outcomes.size());
  for (const auto& row : contents.outcomes) {
    auto p = flatten_params(row.run.params_json);
    if (!p.ok()) return Error{"run '" + row.run.run_id + "': " + p.error().message};
    params.push_back(std::move(p).value());

    auto& c = counts[key_of(row.run)];
    c.scenario = row.run.scenario;
    c.mode = row.run.mode;
    c.builds.insert(build_label(row.run.build));
    count_outcome(c, row.result.outcome);
    const auto it = params.back().find("collider_speed_kmh");
    if (it != params.back().end() && it->second.number) {
      auto& acc = speed[{key_of(row.run), *it->second.number}];
      if (row.result.reaction_time_s) acc.reaction.add(*row.result.reaction_time_s);
      if (std::isfinite(row.result.closest_distance_m)) acc.closest.add(row.result.closest_distance_m);
      if (std::isfinite(row.result.min_ttc_s)) acc.ttc.add(row.result.min_ttc_s);
      if (std::isfinite(row.result.pet_s)) acc.pet.add(row.result.pet_s);
    }
  }
  for (auto& [k, c] : counts) rep.outcomes.push_back(c);

  // Runs per speed group (every run, even those without reaction time or coexistence).
  std::map<std::pair<Key, double>, int> speed_runs;
  for (std::size_t i = 0; i < contents.outcomes.size(); ++i) {
    const auto it = params[i].find("collider_speed_kmh");
    if (it != params[i].end() && it->second.number) ++speed_runs[{key_of(contents.outcomes[i].run), *it->second.number}];
  }
  for (const auto& [k, acc] : speed) {
    SpeedStats s;
    s.scenario = std::get<0>(k.first);
    s.mode = std::get<2>(k.first);
    s.collider_speed_kmh = k.second;
    s.runs = speed_runs[k];
    s.with_reaction = acc.reaction.n;
    s.reaction_mean_s = acc.reaction.mean();
    s.reaction_min_s = acc.reaction.min;
    s.reaction_max_s = acc.reaction.max;
    s.with_closest = acc.closest.n;
    s.closest_mean_m = acc.closest.mean();
    s.closest_min_m = acc.closest.min;
    s.with_ttc = acc.ttc.n;
    s.ttc_min_s = acc.ttc.min;
    s.with_pet = acc.pet.n;
    s.pet_mean_s = acc.pet.mean();
    s.reaction_ci95 = mean_interval(acc.reaction.values).ci95;
    s.closest_ci95 = mean_interval(acc.closest.values).ci95;
    rep.by_speed.push_back(s);
  }

  // Channel studies: radio.* parameters that take more than one value across the store.
  std::map<std::string, std::set<std::string>> radio_values;
  for (const auto& p : params)
    for (const auto& [name, v] : p)
      if (name.rfind("radio.", 0) == 0) radio_values[name].insert(v.text);
  for (const auto& [name, values] : radio_values) {
    if (values.size() < 2) continue;
    rep.radio_params.push_back(name);
    struct Group {
      ChannelPoint point;
      int crash = 0, near = 0;
      Acc reward, delivered_scheduled, loss;
    };
    // Sort numerically when the value is a number: 2 < 10, not "10" < "2".
    using CKey = std::tuple<int, double, std::string, Key>;
    std::map<CKey, Group> groups;
    for (std::size_t i = 0; i < contents.outcomes.size(); ++i) {
      const auto it = params[i].find(name);
      if (it == params[i].end()) continue;
      const auto& row = contents.outcomes[i];
      const ParamValue& v = it->second;
      auto& g = groups[{v.number ? 0 : 1, v.number.value_or(0.0), v.text, key_of(row.run)}];
      g.point.param = name;
      g.point.value = v.text;
      g.point.numeric = v.number;
      g.point.scenario = row.run.scenario;
      g.point.mode = row.run.mode;
      ++g.point.runs;
      if (row.result.outcome == Outcome::kCrash) ++g.crash;
      if (row.result.outcome == Outcome::kNearMiss) ++g.near;
      if (row.result.reward_ratio) g.reward.add(*row.result.reward_ratio);
      if (row.result.delivered_scheduled_ratio) g.delivered_scheduled.add(*row.result.delivered_scheduled_ratio);
      if (row.result.object_loss_rate) g.loss.add(*row.result.object_loss_rate);
    }
    for (auto& [k, g] : groups) {
      g.point.crash_rate = static_cast<double>(g.crash) / g.point.runs;
      g.point.near_miss_rate = static_cast<double>(g.near) / g.point.runs;
      g.point.reward_ratio_mean = g.reward.mean();
      g.point.delivered_scheduled_mean = g.delivered_scheduled.mean();
      g.point.object_loss_mean = g.loss.mean();
      rep.channel.push_back(g.point);
    }
  }
  build_attack_rows(contents, params, rep);
  build_rate_mac(contents, params, radio_values, rep);
  build_awareness_rows(contents, params, rep);
  build_shares(contents, params, grouping, rep);
  rep.alpha = grouping.alpha;
  rep.channel_need = build_channel_need(contents.outcomes, params, ChannelNeedOptions{grouping.alpha});
  return rep;
}

Status explain_report(const Store& store, const StoreContents& contents, Report& rep) {
  if (rep.channel_need.empty()) return ok_status();
  std::vector<std::map<std::string, ParamValue>> params;
  for (const auto& row : contents.outcomes) {
    auto p = flatten_params(row.run.params_json);
    if (!p.ok()) return Error{"run '" + row.run.run_id + "': " + p.error().message};
    params.push_back(std::move(p).value());
  }
  return explain_channel_need(store, contents.outcomes, params, rep.channel_need, ChannelNeedOptions{rep.alpha});
}

namespace {

// The class columns of an outcome table, worst first, as header and as one row's fractions.
std::string outcome_header() {
  return pad("crash", 9, false) + pad("near_miss", 11, false) + pad("deadlock", 10, false) + pad("incomplete", 12, false) +
         pad("safe", 9, false);
}
std::string outcome_cells(const OutcomeCounts& c) {
  return pad(pct(c.fraction(Outcome::kCrash)), 9, false) + pad(pct(c.fraction(Outcome::kNearMiss)), 11, false) +
         pad(pct(c.fraction(Outcome::kDeadlock)), 10, false) + pad(pct(c.fraction(Outcome::kIncomplete)), 12, false) +
         pad(pct(c.fraction(Outcome::kSafe)), 9, false);
}

}  // namespace

std::string format_report_text(const Report& rep) {
  std::ostringstream os;
  os << "runs: " << rep.runs_total << " (" << rep.runs_failed << " failed) from " << format_builds(rep.builds) << "\n\n";
  {
    std::string by;
    for (const auto& k : rep.by) by += (by.empty() ? "" : " x ") + k;
    os << "Outcomes per " << by << " (share of runs with its 95% Wilson interval, as chapter 4 Fig. 4.9)\n";
    std::vector<std::size_t> widths;
    for (std::size_t i = 0; i < rep.by.size(); ++i) {
      std::size_t w = rep.by[i].size();
      for (const auto& g : rep.groups) w = std::max(w, g.keys[i].second.size());
      widths.push_back(w + 2);
      os << pad(rep.by[i], w + 2);
    }
    os << pad("runs", 6, false) << pad("cfgs", 6, false);
    for (Outcome o : kClassOrder) os << pad(outcome_name(o), 21, false);
    os << "\n";
    for (const auto& g : rep.groups) {
      for (std::size_t i = 0; i < g.keys.size(); ++i) os << pad(g.keys[i].second, widths[i]);
      os << pad(std::to_string(g.runs), 6, false) << pad(std::to_string(g.configurations), 6, false);
      for (const auto& c : g.classes)
        os << pad(percent_with_interval(c.share, c.ci95), 21, false);
      os << "\n";
    }
    if (const auto& need = rep.repetition_need) {
      os << "Widest interval +-" << fmt(100.0 * need->half_width, 1) << " points (" << need->group << ", " << need->outcome
         << ", " << need->repetitions << (need->repetitions == 1 ? " repetition" : " repetitions") << " per configuration); ";
      if (need->needed)
        os << "every interval under +-5 points needs about " << *need->needed << " repetitions per configuration at the observed shares\n";
      else
        os << "no repetition count found that brings every interval under +-5 points\n";
    }
  }
  if (rep.max_repetitions > 1) {
    os << "\nClass distribution per configuration over its repetitions (runs of each class)\n";
    std::size_t w = 13;
    for (const auto& d : rep.configs) w = std::max(w, d.label.size());
    os << pad("configuration", w + 2) << pad("runs", 6, false);
    for (Outcome o : kClassOrder) os << pad(outcome_name(o), 12, false);
    os << "\n";
    for (const auto& d : rep.configs) {
      os << pad(d.label, w + 2) << pad(std::to_string(d.runs), 6, false);
      for (Outcome o : kClassOrder) {
        const auto it = d.classes.find(outcome_name(o));
        os << pad(std::to_string(it == d.classes.end() ? 0 : it->second), 12, false);
      }
      os << "\n";
    }
  }
  if (!rep.by_speed.empty()) {
    os << "\nReaction time and closest distance by collider speed (as Fig. 4.10; ci95 = 95% t interval of the mean)\n";
    os << pad("scenario", 22) << pad("mode", 10) << pad("km/h", 6, false) << pad("runs", 6, false)
       << pad("react_n", 9, false) << pad("react_mean_s", 14, false) << pad("react_min_s", 13, false)
       << pad("react_max_s", 13, false) << pad("closest_mean_m", 16, false) << pad("closest_min_m", 15, false)
       << pad("ttc_min_s", 11, false) << pad("pet_mean_s", 12, false) << pad("react_ci95_s", 16, false)
       << pad("closest_ci95_m", 16, false) << "\n";
    for (const auto& s : rep.by_speed) {
      auto opt = [](const std::optional<double>& v, int d) { return v ? fmt(*v, d) : std::string("-"); };
      auto ci = [](const std::optional<Interval>& v) { return v ? fmt(v->low, 2) + "," + fmt(v->high, 2) : std::string("-"); };
      os << pad(s.scenario, 22) << pad(s.mode, 10) << pad(fmt(s.collider_speed_kmh, 0), 6, false)
         << pad(std::to_string(s.runs), 6, false) << pad(std::to_string(s.with_reaction), 9, false)
         << pad(opt(s.reaction_mean_s, 2), 14, false) << pad(opt(s.reaction_min_s, 2), 13, false)
         << pad(opt(s.reaction_max_s, 2), 13, false) << pad(opt(s.closest_mean_m, 2), 16, false)
         << pad(opt(s.closest_min_m, 2), 15, false) << pad(opt(s.ttc_min_s, 2), 11, false)
         << pad(opt(s.pet_mean_s, 2), 12, false) << pad(ci(s.reaction_ci95), 16, false) << pad(ci(s.closest_ci95), 16, false)
         << "\n";
    }
  }
  for (const auto& param : rep.radio_params) {
    os << "\nChannel study: " << param << "\n";
    os << pad("value", 12) << pad("scenario", 22) << pad("mode", 10) << pad("runs", 6, false)
       << pad("crash", 9, false) << pad("near_miss", 11, false) << pad("reward_ratio", 14, false)
       << pad("deliv/sched", 13, false) << pad("object_loss", 13, false) << "\n";
    for (const auto& p : rep.channel) {
      if (p.param != param) continue;
      os << pad(p.value, 12) << pad(p.scenario, 22) << pad(p.mode, 10) << pad(std::to_string(p.runs), 6, false)
         << pad(pct(p.crash_rate), 9, false) << pad(pct(p.near_miss_rate), 11, false)
         << pad(p.reward_ratio_mean ? fmt(*p.reward_ratio_mean, 3) : "-", 14, false)
         << pad(p.delivered_scheduled_mean ? fmt(*p.delivered_scheduled_mean, 3) : "-", 13, false)
         << pad(p.object_loss_mean ? fmt(*p.object_loss_mean, 3) : "-", 13, false) << "\n";
    }
  }
  if (!rep.rate_mac.empty()) {
    os << "\nCrash rate by data-plane rate and MAC (radio.rate_mbps x radio.mac)\n";
    os << pad("scenario", 22) << pad("mode", 10) << pad("mac", 6) << pad("rate_mbps", 11, false) << pad("runs", 6, false)
       << pad("crash", 9, false) << pad("near_miss", 11, false) << "\n";
    for (const auto& p : rep.rate_mac)
      os << pad(p.scenario, 22) << pad(p.mode, 10) << pad(p.mac, 6) << pad(fmt_value(p.rate_mbps), 11, false)
         << pad(std::to_string(p.runs), 6, false) << pad(pct(p.crash_rate()), 9, false)
         << pad(pct(p.near_miss_rate()), 11, false) << "\n";
    os << "Lowest rate with no crash there and at every higher rate studied:\n";
    for (const auto& z : rep.zero_crash)
      os << "  " << pad(z.scenario, 22) << pad(z.mode, 10) << pad(z.mac, 6)
         << (z.rate_mbps ? fmt_value(*z.rate_mbps) + " Mbps" : std::string("none (crashes at the highest rate studied)")) << "\n";
  }
  os << format_channel_need_text(rep.channel_need, rep.alpha);
  if (!rep.attacks.empty()) {
    os << "\nAttacks and the plausibility defence (detection: forged objects rejected; false rejection: honest ones)\n";
    os << pad("attack", 10) << pad("defense", 9) << pad("scenario", 22) << pad("runs", 6, false) << outcome_header()
       << pad("detection", 11, false) << pad("false_rej", 11, false) << pad("decisions", 11, false) << "\n";
    for (const auto& a : rep.attacks) {
      const OutcomeCounts& c = a.outcomes;
      auto opt = [](const std::optional<double>& v) { return v ? pct(*v) : std::string("-"); };
      os << pad(a.kind, 10) << pad(a.defense ? "on" : "off", 9) << pad(a.scenario, 22) << pad(std::to_string(c.runs), 6, false)
         << outcome_cells(c) << pad(opt(a.detection_rate()), 11, false) << pad(opt(a.false_rejection()), 11, false)
         << pad(std::to_string(a.decisions.malicious + a.decisions.honest), 11, false) << "\n";
    }
  }
  if (!rep.awareness.empty()) {
    os << "\nEnvironmental awareness ratio (share of the vehicles within the radius each equipped vehicle knows)\n";
    os << pad("scenario", 28) << pad("mode", 10) << pad("penetration", 13, false) << pad("radius_m", 10, false)
       << pad("runs", 6, false) << pad("own", 8, false) << pad("with_received", 15, false) << "\n";
    for (const auto& a : rep.awareness)
      os << pad(a.scenario, 28) << pad(a.mode, 10) << pad(fmt(a.penetration, 2), 13, false) << pad(fmt(a.radius_m, 0), 10, false)
         << pad(std::to_string(a.runs), 6, false) << pad(fmt(a.own_mean, 3), 8, false) << pad(fmt(a.combined_mean, 3), 15, false)
         << "\n";
    os << "\nCollective perception (means over runs; AoI = arrival - sender's capture; CBR = busy share of each 100 ms;\n"
          "PRR = data-plane packets decoded by every other vehicle of the domain, by distance; conflicts = equipped pairs in a near miss: TTC, PET or 2 m while crossing)\n";
    os << pad("scenario", 28) << pad("mode", 10) << pad("penetration", 13, false) << pad("aoi_ms", 9, false)
       << pad("cbr", 7, false) << pad("obj/veh/s", 11, false) << pad("prr<100m", 10, false) << pad("prr100-200", 12, false)
       << pad("prr200-300", 12, false) << pad("conflicts", 11, false) << "\n";
    for (const auto& a : rep.awareness) {
      if (a.cp_runs == 0) continue;
      CollectivePerception pooled;
      pooled.prr = a.prr;
      const auto prr = [&](double lo, double hi) {
        const auto v = pooled.prr_between(lo, hi);
        return v ? fmt(*v, 3) : std::string("-");
      };
      os << pad(a.scenario, 28) << pad(a.mode, 10) << pad(fmt(a.penetration, 2), 13, false) << pad(fmt(a.aoi_mean_ms, 1), 9, false)
         << pad(fmt(a.cbr_mean, 3), 7, false) << pad(fmt(a.objects_per_vehicle_s, 2), 11, false) << pad(prr(0, 100), 10, false)
         << pad(prr(100, 200), 12, false) << pad(prr(200, 300), 12, false) << pad(fmt(a.conflicts, 1), 11, false) << "\n";
    }
  }
  bool any_cpm = false;
  for (const auto& a : rep.awareness) any_cpm = any_cpm || a.cpm_runs > 0;
  if (any_cpm) {
    os << "\nETSI CPM (mode cpm; means over runs; per vehicle-second of equipped vehicles present; objects per CPM: mean and\n"
          "the share of CPMs with at most one object)\n";
    os << pad("scenario", 28) << pad("mode", 10) << pad("penetration", 13, false) << pad("runs", 6, false) << pad("cpm/veh/s", 11, false)
       << pad("obj/cpm", 9, false) << pad("<=1 obj", 9, false) << pad("B/veh/s", 10, false) << "\n";
    for (const auto& a : rep.awareness) {
      if (a.cpm_runs == 0) continue;
      std::int64_t total = 0, few = 0;
      for (std::size_t k = 0; k < a.cpm_objects_histogram.size(); ++k) {
        total += a.cpm_objects_histogram[k];
        if (k <= 1) few += a.cpm_objects_histogram[k];
      }
      os << pad(a.scenario, 28) << pad(a.mode, 10) << pad(fmt(a.penetration, 2), 13, false) << pad(std::to_string(a.cpm_runs), 6, false)
         << pad(fmt(a.cpm_messages_per_vehicle_s, 2), 11, false) << pad(fmt(a.cpm_objects_per_message, 2), 9, false)
         << pad(total > 0 ? pct(static_cast<double>(few) / static_cast<double>(total)) : std::string("-"), 9, false)
         << pad(fmt(a.cpm_bytes_per_vehicle_s, 0), 10, false) << "\n";
    }
  }
  return os.str();
}

std::string format_report_json(const Report& rep) {
  nlohmann::json j;
  j["runs_total"] = rep.runs_total;
  j["runs_failed"] = rep.runs_failed;
  j["builds"] = rep.builds;
  j["by"] = rep.by;
  j["groups"] = nlohmann::json::array();
  for (const auto& g : rep.groups) {
    nlohmann::json o;
    for (const auto& [k, v] : g.keys) o[k] = v;
    o["runs"] = g.runs;
    o["configurations"] = g.configurations;
    for (const auto& c : g.classes)
      o["classes"][c.outcome] = {{"share", c.share}, {"ci95_low", c.ci95.low}, {"ci95_high", c.ci95.high}, {"n", c.n}, {"k", c.k}};
    j["groups"].push_back(std::move(o));
  }
  j["configurations"] = nlohmann::json::array();
  for (const auto& d : rep.configs) j["configurations"].push_back({{"label", d.label}, {"runs", d.runs}, {"classes", d.classes}});
  const auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  const auto ci = [](const std::optional<Interval>& v) { return v ? nlohmann::json({v->low, v->high}) : nlohmann::json(nullptr); };
  j["by_speed"] = nlohmann::json::array();
  for (const auto& s : rep.by_speed)
    j["by_speed"].push_back({{"scenario", s.scenario}, {"mode", s.mode}, {"collider_speed_kmh", s.collider_speed_kmh},
                             {"runs", s.runs}, {"reaction_n", s.with_reaction}, {"reaction_mean_s", opt(s.reaction_mean_s)},
                             {"reaction_ci95_s", ci(s.reaction_ci95)}, {"closest_n", s.with_closest},
                             {"closest_mean_m", opt(s.closest_mean_m)}, {"closest_ci95_m", ci(s.closest_ci95)}});
  if (!rep.channel_need.empty()) j["channel_need"] = nlohmann::json::parse(channel_need_json(rep.channel_need, rep.alpha));
  if (const auto& n = rep.repetition_need)
    j["repetition_need"] = {{"group", n->group}, {"outcome", n->outcome}, {"half_width", n->half_width},
                            {"repetitions", n->repetitions}, {"target_half_width", n->target},
                            {"repetitions_needed", n->needed ? nlohmann::json(*n->needed) : nlohmann::json(nullptr)}};
  return j.dump(2) + "\n";
}

Expected<ReportFiles> write_report_files(const Report& rep, const StoreContents& contents, const std::string& out_dir,
                                         const ReportOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) return Error{"report output directory '" + out_dir + "' cannot be created: " + ec.message()};
  ReportFiles files;
  auto write = [&](const std::string& name, const std::string& text) -> Status {
    const std::string path = (fs::path(out_dir) / name).string();
    std::ofstream f(path, std::ios::binary);
    f << text;
    f.close();
    if (!f) return Error{"cannot write report file '" + path + "'"};
    files.csvs.push_back(path);
    return ok_status();
  };

  std::ostringstream oc;
  oc << "scenario,mode,runs,crash,near_miss,deadlock,safe,crash_frac,near_miss_frac,deadlock_frac,safe_frac,builds,"
        "incomplete,incomplete_frac,crash_ci95_low,crash_ci95_high,near_miss_ci95_low,near_miss_ci95_high,"
        "deadlock_ci95_low,deadlock_ci95_high,incomplete_ci95_low,incomplete_ci95_high,safe_ci95_low,safe_ci95_high\n";
  for (const auto& c : rep.outcomes) {
    std::string builds;  // space separated build labels
    for (const auto& b : c.builds) builds += (builds.empty() ? "" : " ") + b;
    oc << csv_field(c.scenario) << ',' << csv_field(c.mode) << ',' << c.runs << ',' << c.crash << ',' << c.near_miss
       << ',' << c.deadlock << ',' << c.safe << ',' << fmt(c.fraction(Outcome::kCrash), 6) << ','
       << fmt(c.fraction(Outcome::kNearMiss), 6) << ',' << fmt(c.fraction(Outcome::kDeadlock), 6) << ','
       << fmt(c.fraction(Outcome::kSafe), 6) << ',' << csv_field(builds) << ',' << c.incomplete << ','
       << fmt(c.fraction(Outcome::kIncomplete), 6);
    for (int k : {c.crash, c.near_miss, c.deadlock, c.incomplete, c.safe}) {
      const Interval i = wilson_interval(k, c.runs);
      oc << ',' << fmt(i.low, 6) << ',' << fmt(i.high, 6);
    }
    oc << '\n';
  }
  AC_TRY(write("outcomes.csv", oc.str()));

  std::ostringstream og;  // the share table as printed (--by keys), one row per group
  for (const auto& k : rep.by) og << csv_field(k) << ',';
  og << "runs,configurations";
  for (Outcome o : kClassOrder) og << ',' << outcome_name(o) << ',' << outcome_name(o) << "_ci95_low," << outcome_name(o) << "_ci95_high";
  og << '\n';
  for (const auto& g : rep.groups) {
    for (const auto& [k, v] : g.keys) og << csv_field(v) << ',';
    og << g.runs << ',' << g.configurations;
    for (const auto& c : g.classes) og << ',' << fmt(c.share, 6) << ',' << fmt(c.ci95.low, 6) << ',' << fmt(c.ci95.high, 6);
    og << '\n';
  }
  AC_TRY(write("groups.csv", og.str()));

  std::ostringstream os;
  os << "scenario,mode,collider_speed_kmh,runs,with_reaction,reaction_mean_s,reaction_min_s,reaction_max_s,"
        "with_closest,closest_mean_m,closest_min_m,with_ttc,ttc_min_s,with_pet,pet_mean_s,reaction_ci95_low_s,"
        "reaction_ci95_high_s,closest_ci95_low_m,closest_ci95_high_m\n";
  for (const auto& s : rep.by_speed) {
    os << csv_field(s.scenario) << ',' << csv_field(s.mode) << ',' << fmt(s.collider_speed_kmh, 3) << ',' << s.runs
       << ',' << s.with_reaction << ',' << fmt(s.reaction_mean_s, 6) << ',' << fmt(s.reaction_min_s, 6) << ','
       << fmt(s.reaction_max_s, 6) << ',' << s.with_closest << ',' << fmt(s.closest_mean_m, 6) << ','
       << fmt(s.closest_min_m, 6) << ',' << s.with_ttc << ',' << fmt(s.ttc_min_s, 6) << ',' << s.with_pet << ','
       << fmt(s.pet_mean_s, 6);
    for (const auto& ci : {s.reaction_ci95, s.closest_ci95})
      os << ',' << (ci ? fmt(ci->low, 6) : std::string()) << ',' << (ci ? fmt(ci->high, 6) : std::string());
    os << '\n';
  }
  AC_TRY(write("by_speed.csv", os.str()));

  std::ostringstream ch;
  ch << "param,value,numeric,scenario,mode,runs,crash_rate,near_miss_rate,reward_ratio_mean,"
        "delivered_scheduled_mean,object_loss_mean\n";
  for (const auto& p : rep.channel)
    ch << csv_field(p.param) << ',' << csv_field(p.value) << ',' << fmt(p.numeric, 6) << ',' << csv_field(p.scenario)
       << ',' << csv_field(p.mode) << ',' << p.runs << ',' << fmt(p.crash_rate, 6) << ',' << fmt(p.near_miss_rate, 6)
       << ',' << fmt(p.reward_ratio_mean, 6) << ',' << fmt(p.delivered_scheduled_mean, 6) << ','
       << fmt(p.object_loss_mean, 6) << '\n';
  AC_TRY(write("channel.csv", ch.str()));

  std::ostringstream rm;
  rm << "scenario,mode,mac,rate_mbps,runs,crash_rate,near_miss_rate\n";
  for (const auto& p : rep.rate_mac)
    rm << csv_field(p.scenario) << ',' << csv_field(p.mode) << ',' << csv_field(p.mac) << ',' << fmt(p.rate_mbps, 6)
       << ',' << p.runs << ',' << fmt(p.crash_rate(), 6) << ',' << fmt(p.near_miss_rate(), 6) << '\n';
  AC_TRY(write("rate_mac.csv", rm.str()));
  AC_TRY(write("channel_need.csv", channel_need_csv(rep.channel_need)));  // header only without a rate axis

  if (!rep.awareness.empty()) {
    std::ostringstream aw;
    aw << "scenario,mode,penetration,radius_m,runs,awareness_own,awareness_with_received,cp_runs,aoi_mean_ms,cbr_mean,"
          "objects_per_vehicle_s,conflicts_per_run\n";
    std::ostringstream pr;
    pr << "scenario,mode,penetration,distance_lo_m,distance_hi_m,intended,received,prr\n";
    for (const auto& a : rep.awareness) {
      aw << csv_field(a.scenario) << ',' << csv_field(a.mode) << ',' << fmt(a.penetration, 6) << ',' << fmt(a.radius_m, 6) << ','
         << a.runs << ',' << fmt(a.own_mean, 6) << ',' << fmt(a.combined_mean, 6) << ',' << a.cp_runs << ','
         << fmt(a.aoi_mean_ms, 6) << ',' << fmt(a.cbr_mean, 6) << ',' << fmt(a.objects_per_vehicle_s, 6) << ','
         << fmt(a.conflicts, 6) << '\n';
      for (const auto& b : a.prr)
        pr << csv_field(a.scenario) << ',' << csv_field(a.mode) << ',' << fmt(a.penetration, 6) << ',' << fmt(b.lo_m, 6) << ','
           << fmt(b.hi_m, 6) << ',' << b.intended << ',' << b.received << ','
           << fmt(static_cast<double>(b.received) / static_cast<double>(b.intended), 6) << '\n';
    }
    AC_TRY(write("awareness.csv", aw.str()));
    std::ostringstream cp;
    cp << "scenario,mode,penetration,cpm_runs,cpm_per_vehicle_s,objects_per_cpm,bytes_per_vehicle_s,objects_histogram\n";
    bool any_cpm = false;
    for (const auto& a : rep.awareness) {
      if (a.cpm_runs == 0) continue;
      any_cpm = true;
      std::string hist;
      for (std::size_t k = 0; k < a.cpm_objects_histogram.size(); ++k) hist += (k ? ";" : "") + std::to_string(a.cpm_objects_histogram[k]);
      cp << csv_field(a.scenario) << ',' << csv_field(a.mode) << ',' << fmt(a.penetration, 6) << ',' << a.cpm_runs << ','
         << fmt(a.cpm_messages_per_vehicle_s, 6) << ',' << fmt(a.cpm_objects_per_message, 6) << ',' << fmt(a.cpm_bytes_per_vehicle_s, 6)
         << ',' << hist << '\n';
    }
    if (any_cpm) AC_TRY(write("cpm.csv", cp.str()));
    AC_TRY(write("prr_distance.csv", pr.str()));
  }

  // One row per run with every parameter as a param.<key> column: what the box plots and pandas read.
  std::vector<std::map<std::string, ParamValue>> params;
  std::set<std::string> keys;
  for (const auto& row : contents.outcomes) {
    auto p = flatten_params(row.run.params_json);
    if (!p.ok()) return Error{"run '" + row.run.run_id + "': " + p.error().message};
    for (const auto& [k, v] : *p) keys.insert(k);
    params.push_back(std::move(p).value());
  }
  std::ostringstream orun;
  orun << "run_id,scenario,mode,seed,outcome,closest_distance_m,crash_time_s,reaction_time_s,aware_own_s,"
          "aware_shared_s,awareness_source,reward_ratio,object_loss_rate,scheduled_latency_ms,staleness_ms,wall_s,sim_s,"
          "delivered_scheduled_ratio,build,min_ttc_s,pet_s,max_drac_mps2,closest_in_conflict_m";
  for (const auto& k : keys) orun << ',' << csv_field("param." + k);
  orun << '\n';
  for (std::size_t i = 0; i < contents.outcomes.size(); ++i) {
    const auto& run = contents.outcomes[i].run;
    const auto& r = contents.outcomes[i].result;
    orun << csv_field(run.run_id) << ',' << csv_field(run.scenario) << ',' << csv_field(run.mode) << ',' << run.seed
         << ',' << outcome_name(r.outcome) << ','
         << (std::isfinite(r.closest_distance_m) ? fmt(r.closest_distance_m, 6) : std::string()) << ','
         << fmt(r.crash_time_s, 6) << ',' << fmt(r.reaction_time_s, 6) << ',' << fmt(r.aware_own_s, 6) << ','
         << fmt(r.aware_shared_s, 6) << ',' << (r.awareness_source ? awareness_source_name(*r.awareness_source) : "")
         << ',' << fmt(r.reward_ratio, 6) << ',' << fmt(r.object_loss_rate, 6) << ',' << fmt(r.scheduled_latency_ms, 6)
         << ',' << fmt(r.staleness_ms, 6) << ',' << fmt(run.wall_s, 6) << ',' << fmt(run.sim_s, 6) << ','
         << fmt(r.delivered_scheduled_ratio, 6) << ',' << csv_field(build_label(run.build));
    for (double v : {r.min_ttc_s, r.pet_s, r.max_drac_mps2, r.closest_in_conflict_m})
      orun << ',' << (std::isfinite(v) ? fmt(v, 6) : std::string());
    for (const auto& k : keys) {
      const auto it = params[i].find(k);
      orun << ',' << (it == params[i].end() ? std::string() : csv_field(it->second.text));
    }
    orun << '\n';
  }
  AC_TRY(write("runs.csv", orun.str()));

  if (!options.plots) {
    files.plot_note = "plots not requested";
    return files;
  }
  std::string script = options.plot_script;
  if (script.empty()) {
    const char* env = std::getenv("AUTOCAST_REPORT_SCRIPT");
    script = env && *env ? env : AUTOCAST_REPORT_SCRIPT;
  }
  if (!fs::exists(script)) {
    files.plot_note = "plot script '" + script + "' not found (set AUTOCAST_REPORT_SCRIPT): wrote the CSVs only";
    return files;
  }
  const auto found = find_python("matplotlib", options.python);
  if (!found) {
    files.plot_note = found.error().message + ": wrote the CSVs only";
    return files;
  }
  const std::string& python = *found;
  const std::string listing = (fs::path(out_dir) / ".plots.txt").string();
  const std::string cmd = shell_quote(python) + " " + shell_quote(script) + " --csv-dir " + shell_quote(out_dir) +
                          " --out " + shell_quote(out_dir) + " --list " + shell_quote(listing);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) return Error{"plot script '" + script + "' failed (exit status " + std::to_string(rc) + "): " + cmd};
  std::ifstream in(listing);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) files.pngs.push_back(line);
  in.close();
  fs::remove(listing, ec);
  return files;
}

}  // namespace autocast::results
