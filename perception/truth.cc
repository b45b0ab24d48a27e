#include "perception/truth.h"

#include <algorithm>

namespace autocast::perception {

TruthView truth_view(const Scene& scene, const Eigen::Vector3d& sensor, VehicleId viewer, const VehicleState& target,
                     double range_m, const TruthVisibilityConfig& c) {
  TruthView view;
  const Eigen::Vector3d scale(target.length_m, target.width_m, target.height_m);
  const Eigen::Isometry3d body = make_pose3(target.pose.x_m, target.pose.y_m, target.z_m, target.pose.heading_rad);
  const Eigen::Vector3d s_body = body.inverse() * sensor;  // the sensor in the target's body frame
  auto trace_to = [&](const Eigen::Vector3d& p) {
    const double dist = (p - sensor).norm();
    if (dist > range_m || dist <= c.end_slack_m) return;
    ++view.samples;
    Ray r;
    r.origin = sensor.cast<float>();
    r.dir = ((p - sensor) / dist).cast<float>();
    r.tfar = static_cast<float>(dist - c.end_slack_m);
    for (int step = 0; step < 8; ++step) {
      Hit h;
      scene.trace(std::span<const Ray>(&r, 1), std::span<Hit>(&h, 1), TraceOptions{TraceMode::kSingle, true});
      const bool on_vehicle = h.hit && h.tag.kind == HitKind::kVehicle;
      if (!h.hit || (on_vehicle && h.tag.vehicle == target.id)) {
        ++view.reached;
        return;
      }
      if (!on_vehicle || h.tag.vehicle != viewer) return;  // blocked by the ground, a building, another vehicle
      r.tnear = h.t + 0.01f;                                // j's own body: look past it
    }
  };
  for (const MeshBox& mb : prototype_boxes(target.vclass)) {
    const Eigen::Vector3d lo = mb.min.cast<double>().cwiseProduct(scale), hi = mb.max.cast<double>().cwiseProduct(scale);
    // Five faces (never the bottom): axis a, side lo/hi; a face faces the sensor when the sensor is beyond it.
    for (int a = 0; a < 3; ++a)
      for (int side = 0; side < 2; ++side) {
        if (a == 2 && side == 0) continue;
        const double plane = side ? hi[a] : lo[a];
        if (side ? s_body[a] <= plane : s_body[a] >= plane) continue;
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const int nu = std::max(2, static_cast<int>(std::ceil((hi[u] - lo[u]) / c.spacing_m)));
        const int nv = std::max(2, static_cast<int>(std::ceil((hi[v] - lo[v]) / c.spacing_m)));
        for (int iu = 0; iu < nu; ++iu)
          for (int iv = 0; iv < nv; ++iv) {
            Eigen::Vector3d q;
            q[a] = plane;
            q[u] = lo[u] + (hi[u] - lo[u]) * (iu + 0.5) / nu;
            q[v] = lo[v] + (hi[v] - lo[v]) * (iv + 0.5) / nv;
            trace_to(body * q);
          }
      }
  }
  return view;
}

void VisibilityAgreement::add(bool rule, bool truth) {
  pairs += 1;
  agree += rule == truth;
  rule_visible += rule;
  truth_visible += truth;
  false_visible += rule && !truth;
  false_hidden += !rule && truth;
}

VisibilityAgreement& VisibilityAgreement::operator+=(const VisibilityAgreement& o) {
  pairs += o.pairs;
  agree += o.agree;
  rule_visible += o.rule_visible;
  truth_visible += o.truth_visible;
  false_visible += o.false_visible;
  false_hidden += o.false_hidden;
  return *this;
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
        const VehicleState* target = world.find(objs[k].truth_vehicle);
        if (!target) continue;
        const bool rule = visible(known, k, viewer, visibility, buildings);
        out.add(rule, truth_view(scene, sj, vj.id, *target, viewer.range_m).visible());
      }
    }
  }
  return out;
}

}  // namespace autocast::perception
