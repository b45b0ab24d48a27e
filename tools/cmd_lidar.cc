// `autocast lidar`: one vehicle's LiDAR view at one moment, as a bird's-eye PNG (points coloured by
// height or hit kind, extracted objects with ids, the shadows they cast), plus a one-line-per-vehicle
// summary of how many points fell on each vehicle. The world comes from a SUMO run of a scenario
// (sim::scene_at / scene_when) or from a synthetic layout (--synthetic) that needs no SUMO.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "perception/lidar.h"
#include "perception/objects.h"
#include "tools/render/render.h"
#include "perception/scene.h"
#include "perception/synthetic.h"
#include "perception/truth.h"
#include "scenarios/scenario.h"
#include "sim/run.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace autocast::tools {

namespace {

struct LidarArgs {
  std::string scenario;
  std::string synthetic;
  std::string vehicle = "ego";
  double at_s = -1.0;
  double collider_distance_m = -1.0;
  std::vector<std::string> sets;
  std::string png;
  std::string model = "HDL-64E";
  std::string color = "height";
  double cell_m = 0.4;
  double range_m = 0.0;
  double extent_m = 60.0;
  int vehicles = 30;
  std::uint64_t seed = 1;
  bool check_visibility = false;
};

void run_lidar(const LidarArgs& a) {
  if (a.scenario.empty() == a.synthetic.empty()) fail("lidar", "give exactly one of --scenario NAME or --synthetic cross|grid|red_light");
  if (a.color != "height" && a.color != "kind") fail("lidar", "--color: '" + a.color + "'; expected height or kind");
  RoadNetwork net;
  WorldSnapshot world;
  std::string where;
  if (!a.synthetic.empty()) {
    auto s = perception::synthetic::by_name(a.synthetic, a.vehicles, a.seed);
    if (!s) fail("lidar", s.error());
    net = std::move(s->net);
    world = std::move(s->world);
    where = "synthetic " + a.synthetic;
  } else {
    if ((a.at_s >= 0) == (a.collider_distance_m >= 0)) fail("lidar", "give exactly one of --at SECONDS or --collider-distance METRES");
    auto sc = scenarios::load_scenario(a.scenario, a.sets);
    if (!sc) fail("lidar", sc.error());
    Expected<sim::SceneAt> scene_at = Error{""};
    if (a.at_s >= 0) {
      scene_at = sim::scene_at(*sc, a.at_s);
    } else {
      const double d = a.collider_distance_m;
      scene_at = sim::scene_when(*sc, [d](const WorldSnapshot& w, const sim::ScenarioPlan& plan) {
        const VehicleState* c = w.find("collider");
        return c && (c->pose.position() - plan.conflict_point).norm() <= d;
      });
    }
    if (!scene_at) fail("lidar", scene_at.error());
    net = std::move(scene_at->network);
    world = std::move(scene_at->world);
    where = a.scenario;
  }
  const VehicleState* self = world.find(a.vehicle);
  if (!self) {
    std::string names;
    for (const auto& v : world.vehicles) names += (names.empty() ? "" : ", ") + v.name;
    fail("lidar", "--vehicle: no vehicle '" + a.vehicle + "' at t=" + std::to_string(world.time.seconds()) + " s; present: " + names);
  }
  auto scene = perception::Scene::build(net);
  if (!scene) fail("lidar", scene.error());
  if (auto st = (*scene)->update(world); !st) fail("lidar", st.error());
  perception::LidarConfig lc;
  lc.model = a.model;
  lc.max_range_m = a.range_m;
  auto lidar = perception::Lidar::create(lc, a.seed, self->id);
  if (!lidar) fail("lidar", lidar.error());
  const perception::PointCloud cloud = lidar->scan(**scene, *self, world.time);

  perception::ExtractionConfig ec;
  ec.cell_m = a.cell_m;
  if (auto st = perception::validate(ec); !st) fail("lidar", st.error());
  auto map = perception::DrivableMap::build(net, std::min(0.25, a.cell_m));
  if (!map) fail("lidar", map.error());
  const perception::ObjectExtractor extractor(&*map, ec);
  const auto objects = extractor.extract(cloud);

  perception::RenderInput in;
  in.net = &net;
  in.world = &world;
  in.cloud = &cloud;
  for (const auto& o : objects) {
    in.boxes.push_back(o.box);
    in.ids.push_back(o.id.value);
  }
  char title[256];
  std::snprintf(title, sizeof title, "%s  vehicle %s  t=%.2f s  %s  %zu points  %zu objects", where.c_str(), self->name.c_str(),
                world.time.seconds(), a.model.c_str(), cloud.points_world.size(), objects.size());
  in.title = title;
  perception::RenderOptions ro;
  ro.half_extent_m = a.extent_m;
  ro.color = a.color == "kind" ? perception::ColorBy::kHitKind : perception::ColorBy::kHeight;
  ro.shadow_range_m = lidar->max_range_m();
  if (auto st = perception::render_bev_png(a.png, in, ro); !st) fail("lidar", st.error());

  std::map<std::int32_t, int> per_vehicle;
  for (const auto& t : cloud.tags)
    if (t.kind == perception::HitKind::kVehicle) per_vehicle[t.vehicle.value]++;
  std::printf("%s: vehicle %s at t=%.2f s, %zu rays, %zu points, %zu objects -> %s\n", where.c_str(), self->name.c_str(),
              world.time.seconds(), cloud.rays_cast, cloud.points_world.size(), objects.size(), a.png.c_str());
  for (const auto& v : world.vehicles) {
    if (v.id == self->id) continue;
    const double d = (v.pose.position() - self->pose.position()).norm();
    std::printf("  %-12s %-8s %-10s %6.1f m  %6d points\n", v.name.c_str(), role_name(v.role), vehicle_class_name(v.vclass), d,
                per_vehicle.count(v.id.value) ? per_vehicle[v.id.value] : 0);
  }
  if (a.check_visibility) {
    for (bool heights : {false, true}) {
      const auto agr = perception::measure_visibility_agreement(**scene, net, world, lc, ec, perception::VisibilityConfig{heights},
                                                                a.seed, true);
      std::printf("visibility vs ray truth (%s): %d pairs, agreement %.4f (rule visible %d, truth visible %d, "
                  "false visible %d, false hidden %d)\n", heights ? "height extension" : "chapter 2-D rule", agr.pairs,
                  agr.ratio(), agr.rule_visible, agr.truth_visible, agr.false_visible, agr.false_hidden);
    }
  }
  for (const auto& o : objects)
    std::printf("  object %-3d centre (%7.2f, %7.2f)  %5.2f x %4.2f m  %5zu points  %7lld bytes\n", o.id.value, o.box.center.x(),
                o.box.center.y(), o.box.length_m, o.box.width_m, o.points_world.size(), static_cast<long long>(o.payload_bytes));
}

}  // namespace

void add_lidar_command(CLI::App& app) {
  auto args = std::make_shared<LidarArgs>();
  CLI::App* c = app.add_subcommand("lidar", "Render one vehicle's LiDAR view (bird's-eye PNG) at one moment");
  c->add_option("--scenario", args->scenario, "scenario name or TOML path (runs SUMO up to the moment)");
  c->add_option("--synthetic", args->synthetic, "synthetic layout instead of a scenario: cross, grid, red_light");
  c->add_option("--vehicle", args->vehicle, "vehicle name (SUMO id), e.g. ego, occluder_0, collider")->capture_default_str();
  c->add_option("--at", args->at_s, "simulation time in seconds");
  c->add_option("--collider-distance", args->collider_distance_m, "instead of --at: first step with the collider this close to the conflict point");
  c->add_option("--set", args->sets, "override a scenario parameter, key=value (repeatable)");
  c->add_option("--png", args->png, "output image")->required();
  c->add_option("--model", args->model, "HDL-64E, VLP-32C, VLP-16, HDL-32E")->capture_default_str();
  c->add_option("--color", args->color, "colour points by height or kind")->capture_default_str();
  c->add_option("--cell", args->cell_m, "BEV cell size in metres")->capture_default_str();
  c->add_option("--range", args->range_m, "max range in metres (0 = the model's)")->capture_default_str();
  c->add_option("--extent", args->extent_m, "image half-width in metres")->capture_default_str();
  c->add_option("--vehicles", args->vehicles, "vehicles in a synthetic cross/grid layout")->capture_default_str();
  c->add_option("--seed", args->seed, "run seed (LiDAR noise, synthetic placement)")->capture_default_str();
  c->add_flag("--check-visibility", args->check_visibility,
              "also compare shadow-casting visibility with Embree ray truth for every (vehicle, object, receiver)");
  c->callback([args] { run_lidar(*args); });
}

}  // namespace autocast::tools
