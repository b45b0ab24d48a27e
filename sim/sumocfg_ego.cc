// check_sumocfg_ego (sim/run.h): a --set ego must be a vehicle, trip or flow member of the user's route
// files that departs before the timeout; read from the XML before SUMO starts, so a typo is an input
// error of one line.
#include <cmath>
#include <fstream>
#include <sstream>

#include "scenarios/sumo_files.h"
#include "sim/run.h"

namespace autocast::sim {

namespace {

// The opening tags <vehicle ...>, <trip ...> and <flow ...> of a SUMO route file (outside comments),
// as the text up to their '>'.
std::vector<std::pair<std::string, std::string>> demand_elements(const std::string& xml) {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t at = 0; (at = xml.find('<', at)) != std::string::npos;) {
    if (xml.compare(at, 4, "<!--") == 0) {
      const std::size_t end = xml.find("-->", at);
      at = end == std::string::npos ? xml.size() : end + 3;
      continue;
    }
    const std::size_t end = std::min(xml.find('>', at), xml.size());
    for (const char* tag : {"vehicle", "trip", "flow"}) {
      const std::size_t n = std::char_traits<char>::length(tag);
      if (xml.compare(at + 1, n, tag) != 0 || at + 1 + n >= xml.size()) continue;
      const char next = xml[at + 1 + n];
      if (next == ' ' || next == '\t' || next == '\n' || next == '\r') out.emplace_back(tag, xml.substr(at, end - at));
    }
    at = end;
  }
  return out;
}

std::optional<std::string> xml_attribute(const std::string& elem, const std::string& name) {
  for (const char q : {'"', '\''}) {
    for (std::size_t at = 0; (at = elem.find(name + "=" + q, at)) != std::string::npos; at += name.size()) {
      const char before = at == 0 ? ' ' : elem[at - 1];
      if (before != ' ' && before != '\t' && before != '\n' && before != '\r') continue;
      const std::size_t from = at + name.size() + 2;
      const std::size_t to = elem.find(q, from);
      if (to != std::string::npos) return elem.substr(from, to - from);
    }
  }
  return std::nullopt;
}

std::optional<double> number(const std::optional<std::string>& text) {
  if (!text || text->empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text->c_str(), &end);
  if (end != text->c_str() + text->size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

Status check_sumocfg_ego(const scenarios::Scenario& sc) {
  const std::string& ego = sc.config.equip.ego;
  if (ego.empty()) return ok_status();
  if (sc.sumocfg.empty())
    return Error{"--set ego = " + ego + ": only for --sumocfg runs (scenario " + sc.name + " has its own ego)"};
  const std::string where = "--set ego = " + ego + " (" + sc.sumocfg.string() + ")";
  if (!sc.config.cooperates())
    return Error{where + ": mode none senses and plans nothing; use --set mode=single, autocast or oracle"};
  AC_ASSIGN_OR_RETURN(const scenarios::SumoConfigFiles files, scenarios::read_sumocfg(sc.sumocfg));
  std::vector<std::filesystem::path> demand = files.routes;
  demand.insert(demand.end(), files.additionals.begin(), files.additionals.end());
  const double timeout_s = sc.config.run.timeout.seconds();
  const auto too_late = [&](double depart_s, const std::string& how) -> Status {
    if (depart_s <= timeout_s) return ok_status();
    return Error{where + ": departs at " + std::to_string(depart_s) + " s (" + how + "), after timeout_s = " +
                 std::to_string(timeout_s) + ": it would never be driven; raise --set timeout_s above " +
                 std::to_string(static_cast<long long>(std::ceil(depart_s))) + " or pick a vehicle that departs earlier"};
  };
  std::vector<std::string> known;  // a few ids the user could pick instead (for the message)
  for (const auto& file : demand) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return Error{file.string() + ": cannot read the route file"};
    std::ostringstream text;
    text << in.rdbuf();
    for (const auto& [tag, elem] : demand_elements(text.str())) {
      const std::optional<std::string> id = xml_attribute(elem, "id");
      if (!id) continue;
      if (known.size() < 4) known.push_back(tag == "flow" ? *id + ".0" : *id);
      if (tag != "flow") {
        if (*id != ego) continue;
        // depart="triggered" or similar: only the run can tell.
        if (const auto d = number(xml_attribute(elem, "depart"))) return too_late(*d, "its depart in " + file.filename().string());
        return ok_status();
      }
      // Flow FLOW's vehicles are FLOW.0, FLOW.1, ... (SUMO's naming), the n-th at begin + n periods.
      if (ego.size() <= id->size() + 1 || ego.compare(0, id->size(), *id) != 0 || ego[id->size()] != '.') continue;
      const std::string tail = ego.substr(id->size() + 1);
      if (tail.find_first_not_of("0123456789") != std::string::npos) continue;
      const double n = std::strtod(tail.c_str(), nullptr);
      const double begin = number(xml_attribute(elem, "begin")).value_or(0.0);
      const std::optional<double> end = number(xml_attribute(elem, "end"));
      const std::optional<double> count = number(xml_attribute(elem, "number"));
      std::optional<double> period = number(xml_attribute(elem, "period"));
      if (!period)
        if (const auto vph = number(xml_attribute(elem, "vehsPerHour")); vph && *vph > 0) period = 3600.0 / *vph;
      if (!period && count && end && *count > 0) period = (*end - begin) / *count;
      if (count && n >= *count)
        return Error{where + ": flow " + *id + " in " + file.filename().string() + " has only " +
                     std::to_string(static_cast<long long>(*count)) + " vehicles; use ego = " + *id + ".0 .. " + *id + "." +
                     std::to_string(static_cast<long long>(*count) - 1)};
      if (!period) return ok_status();  // a random flow (probability, exp period): only the run can tell
      const double depart = begin + n * *period;
      if (end && depart >= *end)
        return Error{where + ": flow " + *id + " in " + file.filename().string() + " ends at " + std::to_string(*end) + " s, before its vehicle " + tail};
      return too_late(depart, "flow " + *id + ": begin + " + tail + " x " + std::to_string(*period) + " s");
    }
  }
  std::string some;
  for (const auto& k : known) some += (some.empty() ? "" : ", ") + k;
  return Error{where + ": no vehicle, trip or flow of the route files defines it" +
               (known.empty() ? std::string{" (they define none)"}
                              : "; they define e.g. " + some + " (a flow F's vehicles are F.0, F.1, ...)")};
}

}  // namespace autocast::sim
