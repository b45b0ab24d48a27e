#include "scenarios/sweep.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <toml++/toml.h>

#include "scenarios/scenario.h"

namespace autocast::scenarios {
namespace {

std::string at(const std::string& file, const toml::node& n) {
  return file + ":" + std::to_string(n.source().begin.line) + ":" + std::to_string(n.source().begin.column);
}

Expected<std::string> scalar_text(const std::string& file, const toml::node& n, const std::string& key) {
  if (auto b = n.value_exact<bool>()) return std::string(*b ? "true" : "false");
  if (auto i = n.value_exact<std::int64_t>()) return std::to_string(*i);
  if (auto d = n.value_exact<double>()) return param_to_string(*d);
  if (auto s = n.value_exact<std::string>()) return *s;
  return Error{at(file, n) + ": " + key + ": expected a boolean, number or string"};
}

// A sweep file that says two things is refused: a value listed twice on one axis would announce and
// run a configuration twice but store it once.
Status check_distinct_values(const std::string& where, const SweepAxis& axis) {
  for (std::size_t i = 0; i < axis.values.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (axis.values[i] == axis.values[j])
        return Error{where + ": axes." + axis.key + ": '" + axis.values[i] + "' is listed twice (values " +
                     std::to_string(j + 1) + " and " + std::to_string(i + 1) + "); list each value once"};
  return ok_status();
}

// A key in both [axes] and [fixed]: one of the two would be silently ignored.
Status check_fixed_not_axes(const std::string& path, const toml::table& root, const SweepSpec& spec) {
  const toml::table* fixed = root["fixed"].as_table();
  if (!fixed) return ok_status();
  for (const auto& [k, v] : *fixed)
    for (const auto& axis : spec.axes)
      if (axis.key == k.str())
        return Error{at(path, v) + ": fixed." + axis.key + ": '" + axis.key +
                     "' is also an axis ([axes]); give it in one place"};
  return ok_status();
}

// `--set` over an axis would replace every value of the axis with one: refused, like the above.
Status check_sets_not_axes(const SweepSpec& spec, const std::vector<std::string>& extra_sets) {
  for (const auto& set : extra_sets) {
    const std::string key = set.substr(0, set.find('='));
    for (const auto& axis : spec.axes)
      if (axis.key == key)
        return Error{"--set " + set + ": '" + key + "' is an axis of " + spec.file +
                     "; change the axis (or drop it) instead of overriding it"};
  }
  return ok_status();
}

// Runs that resolve to one configuration (e.g. axis values 20 and 20.0) would be announced twice and
// stored once. `resolved[k]` is run k's scenario and resolved parameters.
Status check_distinct_runs(const SweepSpec& spec, const std::vector<SweepRun>& runs,
                           const std::vector<std::string>& resolved) {
  std::map<std::string, std::size_t> seen;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto [it, fresh] = seen.emplace(resolved[k], k);
    if (fresh) continue;
    const SweepRun& a = runs[it->second];
    const SweepRun& b = runs[k];
    std::string differ;
    for (std::size_t t = 0; t < a.assignments.size() && t < b.assignments.size(); ++t)
      if (a.assignments[t] != b.assignments[t])
        differ += (differ.empty() ? "" : ", ") + a.assignments[t] + " and " + b.assignments[t];
    return Error{spec.file + ": runs " + std::to_string(a.index + 1) + " and " + std::to_string(b.index + 1) +
                 " are the same configuration (" + (differ.empty() ? "the same values" : differ) +
                 " mean the same); list each value once"};
  }
  return ok_status();
}

}  // namespace

Expected<SweepSpec> load_sweep(const std::string& path) {
  std::error_code ec;  // the throwing overload aborts on a path the OS rejects (e.g. too long)
  if (!std::filesystem::exists(path, ec)) return Error{path + ": sweep file not found"};
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    return Error{path + ":" + std::to_string(e.source().begin.line) + ":" + std::to_string(e.source().begin.column) +
                 ": TOML parse error: " + std::string(e.description())};
  }
  SweepSpec spec;
  spec.file = path;
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key != "name" && key != "scenarios" && key != "axes" && key != "fixed" && key != "description" && key != "repeat")
      return Error{at(path, v) + ": unknown key '" + key + "' (expected name, description, scenarios, axes, fixed, repeat)"};
  }
  if (const toml::node* rep = root.get("repeat")) {
    const auto n = rep->value_exact<std::int64_t>();
    if (!n || *n < 1 || *n > static_cast<std::int64_t>(kMaxSweepRuns))
      return Error{at(path, *rep) + ": repeat: expected an integer >= 1 (repetitions, seeds 1..N of every configuration)"};
    spec.repeat = static_cast<int>(*n);
  }
  spec.name = root["name"].value_or(std::filesystem::path(path).stem().string());
  const toml::array* sc = root["scenarios"].as_array();
  if (!sc || sc->empty()) return Error{path + ": scenarios: expected a non-empty list of scenario names"};
  for (const auto& n : *sc) {
    auto s = n.value<std::string>();
    if (!s) return Error{at(path, n) + ": scenarios: expected strings"};
    // A SUMO configuration is found beside the sweep file, wherever the sweep is started from.
    if (s->ends_with(".sumocfg") && std::filesystem::path(*s).is_relative())
      *s = (std::filesystem::absolute(path).parent_path() / *s).lexically_normal().string();
    spec.scenarios.push_back(*s);
  }
  if (const toml::table* axes = root["axes"].as_table()) {
    std::vector<std::uint32_t> lines;
    for (const auto& [k, v] : *axes) {
      SweepAxis axis;
      axis.key = std::string(k.str());
      if (!find_param(axis.key))
        return Error{at(path, v) + ": axes." + axis.key + ": unknown parameter (autocast scenarios lists them)"};
      if (const toml::array* a = v.as_array()) {
        for (const auto& e : *a) {
          auto t = scalar_text(path, e, "axes." + axis.key);
          if (!t) return t.error();
          axis.values.push_back(*t);
        }
      } else if (const toml::table* r = v.as_table()) {
        const auto from = (*r)["from"].value<double>(), to = (*r)["to"].value<double>(), step = (*r)["step"].value<double>();
        if (!from || !to || !step || *step <= 0 || *to < *from)
          return Error{at(path, v) + ": axes." + axis.key + ": expected { from = A, to = B, step = S } with S > 0 and B >= A"};
        // Checked before anything is allocated: a huge (or NaN) count would exhaust memory.
        const double steps = std::floor((*to - *from) / *step + 1e-9);
        if (!(steps < static_cast<double>(kMaxAxisValues)))
          return Error{at(path, v) + ": axes." + axis.key + ": { from, to, step } gives more than " +
                       std::to_string(kMaxAxisValues) + " values"};
        const long n = std::lround(steps);
        for (long i = 0; i <= n; ++i) axis.values.push_back(param_to_string(*from + static_cast<double>(i) * *step));
      } else {
        return Error{at(path, v) + ": axes." + axis.key + ": expected a list of values or { from, to, step }"};
      }
      if (axis.values.empty()) return Error{at(path, v) + ": axes." + axis.key + ": empty list of values"};
      if (auto st = check_distinct_values(at(path, v), axis); !st) return st.error();
      lines.push_back(v.source().begin.line);
      spec.axes.push_back(std::move(axis));
    }
    // toml++ tables iterate by key; the sweep's order is the file's order.
    std::vector<std::size_t> order(spec.axes.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return lines[a] < lines[b]; });
    std::vector<SweepAxis> sorted;
    for (std::size_t i : order) sorted.push_back(std::move(spec.axes[i]));
    spec.axes = std::move(sorted);
  }
  if (auto st = check_fixed_not_axes(path, root, spec); !st) return st.error();
  if (const toml::table* fixed = root["fixed"].as_table()) {
    for (const auto& [k, v] : *fixed) {
      auto t = scalar_text(path, v, "fixed." + std::string(k.str()));
      if (!t) return t.error();
      spec.fixed.push_back(std::string(k.str()) + "=" + *t);
    }
  }
  return spec;
}

namespace {
constexpr long long kMaxSeed = 9000000000000000000LL;  // the seed parameter's range (scenarios/params.cc)
bool sets_seed(const std::string& assignment) { return assignment.rfind("seed=", 0) == 0; }
}  // namespace

Status check_repetitions(int repeat, long long seed_offset) {
  if (repeat < 1) return Error{"--repeat = " + std::to_string(repeat) + ": expected an integer >= 1 (repetitions per configuration)"};
  if (seed_offset < 0 || seed_offset > kMaxSeed - repeat)
    return Error{"--seed-offset = " + std::to_string(seed_offset) + ": expected an integer >= 0 (seeds run are offset + 1 .. offset + repeat)"};
  return ok_status();
}

Expected<std::vector<SweepRun>> expand_sweep(const SweepSpec& spec, const std::vector<std::string>& extra_sets) {
  if (auto st = check_sets_not_axes(spec, extra_sets); !st) return st.error();
  AC_TRY(check_repetitions(spec.repeat, spec.seed_offset));
  const bool repeated = spec.repeat > 1 || spec.seed_offset > 0;
  if (repeated) {
    // The seed is the repetition: a seed of its own would make every repetition the same run.
    for (const auto& a : spec.axes)
      if (a.key == "seed") return Error{spec.file + ": axes.seed: the seed is the repetition axis; use repeat = N (or --repeat) instead"};
    for (const auto& f : spec.fixed)
      if (sets_seed(f)) return Error{spec.file + ": fixed.seed: the seed is the repetition axis; drop it or drop repeat / --seed-offset"};
    for (const auto& e : extra_sets)
      if (sets_seed(e)) return Error{"--set " + e + ": the seed is the repetition axis; drop it or drop --repeat / --seed-offset"};
  }
  std::size_t total = 0;
  for (std::size_t s = 0; s < spec.scenarios.size() && total <= kMaxSweepRuns; ++s) {
    std::size_t per_scenario = 1;
    for (const auto& a : spec.axes) {
      if (a.values.empty()) return Error{spec.file + ": axes." + a.key + ": empty list of values"};
      per_scenario = per_scenario > kMaxSweepRuns / a.values.size() ? kMaxSweepRuns + 1 : per_scenario * a.values.size();
    }
    total += per_scenario;
  }
  total = total > kMaxSweepRuns / static_cast<std::size_t>(spec.repeat) ? kMaxSweepRuns + 1 : total * static_cast<std::size_t>(spec.repeat);
  if (total > kMaxSweepRuns)
    return Error{spec.file + ": the sweep expands to more than " + std::to_string(kMaxSweepRuns) + " runs"};
  std::vector<SweepRun> runs;
  for (int rep = 0; rep < spec.repeat; ++rep) {
    for (const auto& scenario : spec.scenarios) {
      std::vector<std::size_t> idx(spec.axes.size(), 0);
      while (true) {
        SweepRun r;
        r.index = runs.size();
        r.scenario = scenario;
        r.assignments = spec.fixed;
        for (std::size_t a = 0; a < spec.axes.size(); ++a)
          r.assignments.push_back(spec.axes[a].key + "=" + spec.axes[a].values[idx[a]]);
        r.assignments.insert(r.assignments.end(), extra_sets.begin(), extra_sets.end());
        if (repeated) r.assignments.push_back("seed=" + std::to_string(spec.seed_offset + rep + 1));
        runs.push_back(std::move(r));
        // Odometer increment, last axis fastest.
        std::size_t a = spec.axes.size();
        while (a > 0 && ++idx[a - 1] == spec.axes[a - 1].values.size()) idx[--a] = 0;
        if (a == 0) break;
      }
    }
  }
  // Validate every run up front so a bad value fails before anything runs or is written. The seed
  // never makes a configuration invalid: the first seed-set stands for the others (and two runs of
  // it that are one configuration are so in every set).
  const std::size_t per_set = runs.size() / static_cast<std::size_t>(spec.repeat);
  const std::vector<SweepRun> first_set(runs.begin(), runs.begin() + static_cast<std::ptrdiff_t>(per_set));
  std::vector<std::string> resolved;
  for (const auto& r : first_set) {
    auto sc = load_scenario(r.scenario, r.assignments);
    if (!sc) return Error{spec.file + ": " + sc.error().message};
    resolved.push_back(sc->name + "\n" + sc->params.to_json());
  }
  if (auto st = check_distinct_runs(spec, first_set, resolved); !st) return st.error();
  return runs;
}

std::vector<SweepRun> shard(const std::vector<SweepRun>& runs, int i, int n) {
  std::vector<SweepRun> out;
  for (const auto& r : runs)
    if (static_cast<int>(r.index % static_cast<std::size_t>(n)) == i) out.push_back(r);
  return out;
}

Status parse_shard(const std::string& text, int& i, int& n) {
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t p1 = 0, p2 = 0;
    i = std::stoi(text.substr(0, slash), &p1);
    n = std::stoi(text.substr(slash + 1), &p2);
    if (p1 != slash || p2 != text.size() - slash - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    return Error{"--shard = '" + text + "': expected I/N with 0 <= I < N (e.g. 0/4)"};
  }
  if (n < 1 || i < 0 || i >= n) return Error{"--shard = '" + text + "': expected I/N with 0 <= I < N (e.g. 0/4)"};
  return ok_status();
}

}  // namespace autocast::scenarios
