#include "perception/truth.h"

#include <algorithm>

namespace autocast::perception {

bool truth_visible(const Scene& scene, const Eigen::Vector3d& sensor, VehicleId viewer, VehicleId target,
                   std::span<const Eigen::Vector3f> points, double range_m, const TruthVisibilityConfig& c) {
  if (points.empty()) return false;
  const std::size_t stride = std::max<std::size_t>(1, points.size() / static_cast<std::size_t>(std::max(1, c.max_points)));
  for (std::size_t i = 0; i < points.size(); i += stride) {
    const Eigen::Vector3d p = points[i].cast<double>();
    const double dist = (p - sensor).norm();
    if (dist > range_m || dist <= c.end_slack_m) continue;
    Ray r;
    r.origin = sensor.cast<float>();
    r.dir = ((p - sensor) / dist).cast<float>();
    r.tfar = static_cast<float>(dist - c.end_slack_m);
    for (int step = 0; step < 8; ++step) {
      Hit h;
      scene.trace(std::span<const Ray>(&r, 1), std::span<Hit>(&h, 1), TraceOptions{TraceMode::kSingle, true});
      if (!h.hit) return true;
      if (h.tag.kind == HitKind::kVehicle && h.tag.vehicle == target) return true;
      if (h.tag.kind == HitKind::kVehicle && h.tag.vehicle == viewer) {  // j's own roof: look past it
        r.tnear = h.t + 0.01f;
        continue;
      }
      break;  // blocked by a building, another vehicle or the ground
    }
  }
  return false;
}

VisibilityAgreement measure_visibility_agreement(const Scene& scene, const RoadNetwork& net, const WorldSnapshot& world,
                                                 const LidarConfig& lidar, const ExtractionConfig& extraction,
                                                 const VisibilityConfig& visibility, std::uint64_t run_seed,
                                                 bool map_occluders, int threads) {
  VisibilityAgreement out;
  std::vector<MapOccluder> buildings;
  if (map_occluders)
    for (const auto& b : net.buildings) buildings.push_back(MapOccluder{b.footprint, b.height_m});
  std::vector<Lidar> sensors;
  for (const auto& v : world.vehicles) sensors.push_back(Lidar::create(lidar, run_seed, v.id).value());
  std::vector<Lidar*> ptrs;
  for (auto& l : sensors) ptrs.push_back(&l);
  const auto clouds = scan_all(scene, ptrs, world, threads);
  auto map = DrivableMap::build(net, std::min(0.25, extraction.cell_m));
  const ObjectExtractor ex(map.ok() ? &*map : nullptr, extraction);
  for (std::size_t i = 0; i < world.vehicles.size(); ++i) {
    const VehicleState& vi = world.vehicles[i];
    const auto objs = ex.extract(clouds[i]);
    std::vector<KnownBox> known;
    const Eigen::Vector2d si = clouds[i].sensor_pose.translation().head<2>();
    for (const auto& o : objs) known.push_back(known_box(o, si));
    known.push_back(KnownBox{vi.box(), vi.z_m + vi.height_m});  // i itself
    for (std::size_t j = 0; j < world.vehicles.size(); ++j) {
      if (j == i) continue;
      const VehicleState& vj = world.vehicles[j];
      const Eigen::Vector3d sj = sensors[j].sensor_pose(vj).translation();
      if ((sj.head<2>() - vi.pose.position()).norm() > sensors[i].max_range_m() + sensors[j].max_range_m()) continue;
      const ViewerSensor viewer{sj.head<2>(), sj.z(), sensors[j].max_range_m()};
      for (std::size_t k = 0; k < objs.size(); ++k) {
        if (!objs[k].truth_vehicle.valid() || objs[k].truth_vehicle == vj.id) continue;
        const bool rule = visible(known, k, viewer, visibility, buildings);
        const bool truth = truth_visible(scene, sj, vj.id, objs[k].truth_vehicle, objs[k].points_world, viewer.range_m);
        out.pairs += 1;
        out.agree += rule == truth;
        out.rule_visible += rule;
        out.truth_visible += truth;
        out.false_visible += rule && !truth;
        out.false_hidden += !rule && truth;
      }
    }
  }
  return out;
}

}  // namespace autocast::perception
