#include "sim/ssm_crosscheck.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scenarios/scenario.h"
#include "sim/sumo_traffic.h"

namespace autocast::sim {
namespace {

// The value="" of the first <tag .../> inside the ego-collider conflict element, if a number.
std::optional<double> measure(const std::string& conflict, const std::string& tag) {
  const auto at = conflict.find("<" + tag + " ");
  if (at == std::string::npos) return std::nullopt;
  const auto v = conflict.find("value=\"", at);
  if (v == std::string::npos) return std::nullopt;
  const std::string text = conflict.substr(v + 7, conflict.find('"', v + 7) - v - 7);
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  return end != text.c_str() ? std::optional<double>(x) : std::nullopt;
}

SumoSsm read_ssm(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string xml = ss.str();
  SumoSsm out;
  for (std::size_t at = xml.find("<conflict "); at != std::string::npos; at = xml.find("<conflict ", at + 1)) {
    const std::string element = xml.substr(at, xml.find("</conflict>", at) - at);
    const std::string head = element.substr(0, element.find('>'));
    const bool pair = (head.find("ego=\"ego\"") != std::string::npos && head.find("foe=\"collider\"") != std::string::npos) ||
                      (head.find("ego=\"collider\"") != std::string::npos && head.find("foe=\"ego\"") != std::string::npos);
    if (!pair) continue;
    out.found = true;
    if (auto t = measure(element, "minTTC"); t && (!out.min_ttc_s || *t < *out.min_ttc_s)) out.min_ttc_s = t;
    if (auto p = measure(element, "PET"); p && (!out.pet_s || *p < *out.pet_s)) out.pet_s = p;
  }
  return out;
}

}  // namespace

Expected<SsmCrossCheck> ssm_crosscheck(double delay_s) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("autocast_ssm_" + std::to_string(::getpid()) + "_" + std::to_string(static_cast<int>(delay_s * 100)));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{dir.string() + ": cannot create (" + ec.message() + ")"};
  const auto routes = dir / "pair.rou.xml";
  const auto ssm = dir / "ssm.xml";
  {
    std::ofstream r(routes);
    r << "<routes>\n"
         "  <vType id=\"car\" length=\"4.6\" width=\"1.9\" minGap=\"0\" maxSpeed=\"8.3333\" speedFactor=\"1\" speedDev=\"0\"\n"
         "         jmIgnoreFoeProb=\"1\" jmIgnoreFoeSpeed=\"100\" jmIgnoreJunctionFoeProb=\"1\" jmDriveAfterRedTime=\"1000\"/>\n"
         "  <route id=\"sn\" edges=\"S_in N_out\"/>\n"
         "  <route id=\"we\" edges=\"W_in E_out\"/>\n"
         "  <vehicle id=\"ego\" type=\"car\" route=\"sn\" depart=\"0\" departLane=\"0\" departPos=\"100\" departSpeed=\"max\"/>\n"
         "  <vehicle id=\"collider\" type=\"car\" route=\"we\" depart=\""
      << delay_s << "\" departLane=\"0\" departPos=\"100\" departSpeed=\"max\"/>\n</routes>\n";
    if (!r) return Error{routes.string() + ": cannot write"};
  }
  SsmCrossCheck out;
  out.delay_s = delay_s;
  AC_ASSIGN_OR_RETURN(const auto net, scenarios::build_network(scenarios::scenario_dir() / "nets/intersection/cross"));
  {
    SumoOptions opt;
    opt.net_file = net;
    opt.extra_args = {"-r", routes.string(), "--device.ssm.probability", "1", "--device.ssm.measures", "TTC PET",
                      "--device.ssm.thresholds", "10 10", "--device.ssm.range", "100", "--device.ssm.file", ssm.string()};
    AC_ASSIGN_OR_RETURN(auto traffic, SumoTraffic::start(opt));
    results::SsmTracker tracker;
    for (int k = 0; k < 1500; ++k) {
      AC_TRY(traffic->step());
      const VehicleState* e = nullptr;
      const VehicleState* c = nullptr;
      for (const auto& v : traffic->world().vehicles) {
        if (v.name == "ego") e = &v;
        if (v.name == "collider") c = &v;
      }
      if (e && c) tracker.observe(traffic->now().seconds(), results::moving_box(*e), c->id.value, results::moving_box(*c));
      if (k > 100 && !e && !c) break;  // both arrived
    }
    out.ours = tracker.summary();
  }  // SUMO closes here and writes its conflicts
  out.sumo = read_ssm(ssm);  // the folder stays: libsumo closes its output devices only at the next start
  return out;
}

}  // namespace autocast::sim
