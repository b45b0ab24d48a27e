// Cross-check of our surrogate safety measures against SUMO's own SSM device (device.ssm) on the same
// trajectories: two cars crossing the intersection worlds' junction, both following their lanes. SUMO
// measures on lane geometry (conflict entry / exit along the lanes), we on oriented boxes and a 0.25 m
// raster of the swept paths, so the two agree within a stated tolerance, not exactly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "results/ssm.h"
#include "scenarios/scenario.h"
#include "sim/sumo_traffic.h"

namespace autocast::sim {
namespace {

// PET agreement: SUMO's conflict area is the lanes' crossing area (lane widths), ours the overlap of the
// boxes' swept paths (vehicle widths); PET is the gap between one leaving and the other entering, so the
// two areas' edges move both ends alike and mostly cancel. Tolerance 0.15 s (measured: 0.04 s).
constexpr double kPetTolS = 0.15;

struct SumoSsm {
  std::optional<double> min_ttc_s;
  std::optional<double> pet_s;
  bool found = false;
};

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

// SUMO drives both at constant speed through the junction of the intersection worlds: the ego south
// to north, the collider west to east `delay_s` later, both ignoring the signals and each other
// (junction-model parameters), so the trajectories are SUMO's own lane-following ones. We measure on
// the same snapshots. (SUMO's device aborts on vehicles we place with moveToXY, as the scenario runs
// do: MSDevice_SSM::determinePET asserts, so the scenario runs themselves cannot be cross-checked.)
struct Pair {
  results::SsmSummary ours;
  SumoSsm sumo;
};

Pair run_both(double delay_s) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("autocast_ssm_" + std::to_string(::getpid()) + "_" + std::to_string(static_cast<int>(delay_s * 100)));
  std::filesystem::create_directories(dir);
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
  }
  Pair p;
  auto net = scenarios::build_network(scenarios::scenario_dir() / "nets/intersection/cross");
  EXPECT_TRUE(net.ok()) << net.error().message;
  if (!net.ok()) return p;
  {
    SumoOptions opt;
    opt.net_file = *net;
    opt.extra_args = {"-r", routes.string(), "--device.ssm.probability", "1", "--device.ssm.measures", "TTC PET",
                      "--device.ssm.thresholds", "10 10", "--device.ssm.range", "100", "--device.ssm.file", ssm.string()};
    auto traffic = SumoTraffic::start(opt);
    EXPECT_TRUE(traffic.ok()) << traffic.error().message;
    if (!traffic.ok()) return p;
    results::SsmTracker tracker;
    for (int k = 0; k < 1500; ++k) {
      if (auto st = (*traffic)->step(); !st) {
        ADD_FAILURE() << st.error().message;
        break;
      }
      const VehicleState* e = nullptr;
      const VehicleState* c = nullptr;
      for (const auto& v : (*traffic)->world().vehicles) {
        if (v.name == "ego") e = &v;
        if (v.name == "collider") c = &v;
      }
      if (e && c) tracker.observe((*traffic)->now().seconds(), results::moving_box(*e), c->id.value, results::moving_box(*c));
      if (k > 100 && !e && !c) break;  // both arrived
    }
    p.ours = tracker.summary();
  }  // SUMO closes here and writes its conflicts
  p.sumo = read_ssm(ssm);  // the folder stays: libsumo closes its output devices only at the next start
  return p;
}

TEST(SsmCrossCheck, PetAgreesWithSumosDevice) {
  int compared = 0;
  for (double delay : {1.0, 2.0, 3.0}) {
    const Pair p = run_both(delay);
    std::printf("collider %.1f s later: ours TTC %.2f PET %.2f | SUMO TTC %s PET %s\n", delay, p.ours.min_ttc_s,
                p.ours.pet_s, p.sumo.min_ttc_s ? std::to_string(*p.sumo.min_ttc_s).c_str() : "NA",
                p.sumo.pet_s ? std::to_string(*p.sumo.pet_s).c_str() : "NA");
    ASSERT_TRUE(p.sumo.found) << delay << ": SUMO logged no ego-collider conflict";
    ASSERT_TRUE(p.sumo.pet_s.has_value()) << delay;
    ASSERT_TRUE(std::isfinite(p.ours.pet_s)) << delay;
    EXPECT_NEAR(p.ours.pet_s, *p.sumo.pet_s, kPetTolS) << delay;
    // TTC is not compared: SUMO's crossing TTC takes the lanes' conflict area (lane widths), so two cars
    // that would pass 1 s apart still have one there (4.56 s at 1 s); ours takes the boxes, which never
    // meet at constant velocity (inf).
    ++compared;
  }
  EXPECT_EQ(compared, 3);
}

}  // namespace
}  // namespace autocast::sim
