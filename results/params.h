// Reading a run's params_json for reports and regression: nested objects are flattened to dotted
// keys ("radio": {"bandwidth_mbps": 5} and "radio.bandwidth_mbps": 5 mean the same parameter).
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include "sim/core/status.h"

namespace autocast::results {

struct ParamValue {
  std::string text;               // the value as written in a table ("20", "umi", "true")
  std::optional<double> number;   // set for JSON numbers (and booleans as 0/1)
  bool operator==(const ParamValue&) const = default;
};

// Flattens a JSON object; arrays stay as their JSON text. Error when params_json is not an object.
Expected<std::map<std::string, ParamValue>> flatten_params(std::string_view params_json);

// The flattened parameters minus `drop`, as one canonical JSON object (sorted keys): equal for
// configurations that differ only in key order, nesting or the dropped keys. A key of `defaults`
// (flat key -> JSON value text, e.g. "40", "\"tdma\"", "false") missing from params_json takes that
// value, so a run stored before a parameter existed equals one that sets it to its default.
Expected<std::string> canonical_params(std::string_view params_json, const std::set<std::string>& drop = {},
                                       const std::map<std::string, std::string>& defaults = {});

// What tells configurations apart: "scenario mode {canonical params}", the seed (a repetition) and the
// program version dropped, `defaults` as canonical_params. Shared by report, regress and `runs`.
Expected<std::string> configuration_key(std::string_view scenario, std::string_view mode, std::string_view params_json,
                                        const std::map<std::string, std::string>& defaults = {});

}  // namespace autocast::results
