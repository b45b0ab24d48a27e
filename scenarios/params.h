// Run parameters: a typed schema (name, type, range, meaning) and a resolved set of values.
// Every key a user can `--set` or sweep is declared here, so a typo is an error, never a silent default.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "sim/core/status.h"

namespace autocast::scenarios {

using ParamValue = std::variant<bool, std::int64_t, double, std::string>;

enum class ParamType { kBool, kInt, kDouble, kString };

struct ParamSpec {
  std::string key;
  ParamType type;
  ParamValue default_value;
  double min = -1e300;                 // numeric range, inclusive
  double max = 1e300;
  bool min_exclusive = false;
  std::vector<std::string> choices;    // for strings; empty = any
  std::string help;
  std::string unit;                    // from the key's suffix (_m, _s, _kmh, ...); "" = dimensionless
  // false: how the run executes, not what it computes (threads): left out of the run's stored
  // parameters and its id, so runs that differ only in it are the same run.
  bool affects_results = true;
};

// The unit a key's suffix names ("m" for "near_miss_m"), or "" when it has none.
std::string unit_of_key(const std::string& key);

// The schema of every parameter of a scenario run.
const std::vector<ParamSpec>& param_schema();

// The cooperation modes (mode = NAME) are sim's registry (sim/modes.h), and scenarios cannot include
// sim (core <- modules <- sim <- tools). So sim hands its registry's names to the schema: each entry of
// sim/modes.cc's table is registered here while that file's statics initialise, before main and so
// before any schema is read (the check fails on a later registration). `mode` accepts none and the
// registered names, in registration order. A process without sim (the scenarios tests) registers
// stand-ins itself.
void register_mode_choice(std::string name, std::string help);
const ParamSpec* find_param(const std::string& key);

// Parses `text` as the spec's type and checks its range; `where` names the source for messages
// (e.g. "--set" or "sweep.toml: axis").
Expected<ParamValue> parse_param(const ParamSpec& spec, const std::string& text, const std::string& where);
Status check_param(const ParamSpec& spec, const ParamValue& value, const std::string& where);
std::string param_to_string(const ParamValue& v);
// What values a parameter accepts: "[0, 100]", "(0, 3600]", ">= 0", "none|single|...", "true|false".
std::string param_range(const ParamSpec& spec);

// A resolved set of parameters: schema defaults, overridden by the scenario file, then by --set.
class Params {
 public:
  Params();  // schema defaults
  Status set(const std::string& key, const ParamValue& value, const std::string& where);
  Status set_text(const std::string& key, const std::string& text, const std::string& where);
  // "key=value" as given on the command line.
  Status apply_assignment(const std::string& assignment, const std::string& where);

  double get_double(const std::string& key) const;
  std::int64_t get_int(const std::string& key) const;
  bool get_bool(const std::string& key) const;
  const std::string& get_string(const std::string& key) const;
  const std::map<std::string, ParamValue>& values() const { return values_; }
  // Canonical JSON object text with sorted keys: the basis of the run id.
  std::string to_json() const;
  bool operator==(const Params&) const = default;

 private:
  std::map<std::string, ParamValue> values_;
};

}  // namespace autocast::scenarios
