#include "results/params.h"

#include <nlohmann/json.hpp>

namespace autocast::results {
namespace {

void flatten(const nlohmann::json& j, const std::string& prefix, std::map<std::string, ParamValue>& out) {
  for (const auto& [key, value] : j.items()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (value.is_object()) {
      flatten(value, name, out);
    } else if (value.is_string()) {
      out[name] = {value.get<std::string>(), std::nullopt};
    } else if (value.is_boolean()) {
      out[name] = {value.get<bool>() ? "true" : "false", value.get<bool>() ? 1.0 : 0.0};
    } else if (value.is_number()) {
      out[name] = {value.dump(), value.get<double>()};
    } else {
      out[name] = {value.dump(), std::nullopt};
    }
  }
}

}  // namespace

Expected<std::map<std::string, ParamValue>> flatten_params(std::string_view params_json) {
  const auto j = nlohmann::json::parse(params_json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return Error{"params_json is not valid JSON: '" + std::string(params_json) + "'"};
  if (!j.is_object()) return Error{"params_json must be a JSON object, got '" + std::string(params_json) + "'"};
  std::map<std::string, ParamValue> out;
  flatten(j, "", out);
  return out;
}

Expected<std::string> canonical_params(std::string_view params_json, const std::set<std::string>& drop,
                                       const std::map<std::string, std::string>& defaults) {
  const auto j = nlohmann::json::parse(params_json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    return Error{"params_json must be a JSON object, got '" + std::string(params_json) + "'"};
  // Flatten keeping the JSON values themselves, so 20 and 20.0 and "20" stay distinguishable.
  nlohmann::json flat = nlohmann::json::object();
  auto walk = [&](auto&& self, const nlohmann::json& node, const std::string& prefix) -> void {
    for (const auto& [key, value] : node.items()) {
      const std::string name = prefix.empty() ? key : prefix + "." + key;
      if (value.is_object()) {
        self(self, value, name);
      } else if (!drop.count(name)) {
        flat[name] = value;
      }
    }
  };
  walk(walk, j, "");
  for (const auto& [key, text] : defaults) {
    if (drop.count(key) || flat.contains(key)) continue;
    auto value = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (value.is_discarded() || value.is_object())
      return Error{"default of parameter '" + key + "' is not a JSON value: '" + text + "'"};
    flat[key] = std::move(value);
  }
  return flat.dump();  // nlohmann::json objects keep keys sorted
}

Expected<std::string> configuration_key(std::string_view scenario, std::string_view mode, std::string_view params_json,
                                        const std::map<std::string, std::string>& defaults) {
  AC_ASSIGN_OR_RETURN(std::string params, canonical_params(params_json, {"program_version", "seed"}, defaults));
  return std::string(scenario) + " " + std::string(mode) + " " + params;
}

}  // namespace autocast::results
