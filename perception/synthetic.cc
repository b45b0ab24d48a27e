#include "perception/synthetic.h"

#include <cmath>
#include <cstdio>

#include "sim/core/rng.h"

namespace autocast::perception::synthetic {

namespace {

constexpr double kLaneW = 3.2;
constexpr int kLanesPerDir = 2;

Building block(const std::string& id, double x0, double y0, double x1, double y1, double h) {
  return Building{id, {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, h};
}

// "J1_2"-style ids (snprintf: GCC 12's -Wrestrict misfires on chains of std::string +).
std::string label(char prefix, int i, int j) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%c%d_%d", prefix, i, j);
  return buf;
}

void finish_bounds(RoadNetwork& net) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& l : net.lanes)
    for (const auto& p : l.shape) { lo = lo.cwiseMin(p.head<2>()); hi = hi.cwiseMax(p.head<2>()); }
  for (const auto& b : net.buildings)
    for (const auto& p : b.footprint) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  net.min_xy = lo;
  net.max_xy = hi;
}

VehicleState make_vehicle(int id, VehicleClass c, double x, double y, double heading) {
  VehicleState v;
  v.id = VehicleId{id};
  char name[24];
  std::snprintf(name, sizeof name, "v%d", id);  // (GCC 12 -Wrestrict misfires on "v" + to_string)
  v.name = name;
  v.vclass = c;
  v.vtype = vehicle_class_name(c);
  switch (c) {  // SUMO default vType sizes (length, width, height)
    case VehicleClass::kCar: v.length_m = 4.5; v.width_m = 1.8; v.height_m = 1.5; break;
    case VehicleClass::kTruck: v.length_m = 10.0; v.width_m = 2.5; v.height_m = 3.5; break;
    case VehicleClass::kBus: v.length_m = 12.0; v.width_m = 2.5; v.height_m = 3.4; break;
    case VehicleClass::kBicycle: v.length_m = 1.6; v.width_m = 0.65; v.height_m = 1.7; break;
    case VehicleClass::kPedestrian: v.length_m = 0.215; v.width_m = 0.5; v.height_m = 1.719; break;
  }
  v.pose = {x, y, heading};
  return v;
}

}  // namespace

RoadNetwork cross_network(double arm_m, bool buildings) {
  RoadNetwork net;
  const double J = kLanesPerDir * kLaneW;  // junction half size = road half width
  const char* names[4] = {"E", "N", "W", "S"};
  const Eigen::Vector2d dirs[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  for (int a = 0; a < 4; ++a) {
    const Eigen::Vector2d u = dirs[a];
    for (int inbound = 0; inbound < 2; ++inbound) {
      const Eigen::Vector2d d = inbound ? Eigen::Vector2d(-u) : u;
      const Eigen::Vector2d right(d.y(), -d.x());
      for (int i = 0; i < kLanesPerDir; ++i) {
        Lane l;
        l.edge = std::string(names[a]) + (inbound ? "_in" : "_out");
        l.index = i;
        l.id = l.edge + "_" + std::to_string(i);
        l.width_m = kLaneW;
        const Eigen::Vector2d off = right * kLaneW * (kLanesPerDir - i - 0.5);
        const Eigen::Vector2d near = u * J + off, far = u * arm_m + off;
        const Eigen::Vector2d p0 = inbound ? far : near, p1 = inbound ? near : far;
        l.shape = {{p0.x(), p0.y(), 0.0}, {p1.x(), p1.y(), 0.0}};
        net.lanes.push_back(l);
      }
    }
  }
  net.junctions.push_back(Junction{"C", {0, 0}, {{-J, -J}, {J, -J}, {J, J}, {-J, J}}});
  if (buildings) {
    const double s = J + 6.0, e = arm_m;
    net.buildings.push_back(block("NE", s, s, e, e, 20.0));
    net.buildings.push_back(block("NW", -e, s, -s, e, 20.0));
    net.buildings.push_back(block("SW", -e, -e, -s, -s, 20.0));
    net.buildings.push_back(block("SE", s, -e, e, -s, 20.0));
  }
  finish_bounds(net);
  return net;
}

RoadNetwork grid_network(int n, double block_m) {
  RoadNetwork net;
  const double ext = n * block_m;
  for (int axis = 0; axis < 2; ++axis) {
    for (int k = 0; k <= n; ++k) {
      const double c = k * block_m;
      for (int dir = 0; dir < 2; ++dir) {
        Lane l;
        char buf[32];
        std::snprintf(buf, sizeof buf, "%c%d%c", axis ? 'Y' : 'X', k, dir ? 'b' : 'f');
        l.edge = buf;
        l.id = l.edge + "_0";
        l.width_m = kLaneW;
        // Right-hand traffic: +x drives at y = c - w/2, -x at c + w/2; +y at x = c + w/2, -y at c - w/2.
        Eigen::Vector3d p0, p1;
        if (axis == 0) {
          const double y = c + (dir ? 0.5 : -0.5) * kLaneW;
          p0 = {dir ? ext : 0.0, y, 0};
          p1 = {dir ? 0.0 : ext, y, 0};
        } else {
          const double x = c + (dir ? -0.5 : 0.5) * kLaneW;
          p0 = {x, dir ? ext : 0.0, 0};
          p1 = {x, dir ? 0.0 : ext, 0};
        }
        l.shape = {p0, p1};
        net.lanes.push_back(l);
      }
    }
  }
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double x = i * block_m, y = j * block_m, h = kLaneW;
      net.junctions.push_back(Junction{label('J', i, j), {x, y},
                                       {{x - h, y - h}, {x + h, y - h}, {x + h, y + h}, {x - h, y + h}}});
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x0 = i * block_m + 10, y0 = j * block_m + 10;
      net.buildings.push_back(block(label('B', i, j), x0, y0, x0 + block_m - 20,
                                    y0 + block_m - 20, 12.0 + 4.0 * ((i + j) % 3)));
    }
  finish_bounds(net);
  return net;
}

WorldSnapshot place_vehicles(const RoadNetwork& net, int count, std::uint64_t seed) {
  WorldSnapshot w;
  RngStream rng(seed, "synthetic", 0);
  std::vector<const Lane*> lanes;
  for (const auto& l : net.lanes)
    if (l.allows_cars && !l.internal && l.shape.size() >= 2) lanes.push_back(&l);
  if (lanes.empty()) return w;
  int attempts = 0;
  while (static_cast<int>(w.vehicles.size()) < count && attempts < 100000) {
    ++attempts;
    const Lane& l = *lanes[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(lanes.size()) - 1))];
    const std::size_t seg = static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(l.shape.size()) - 2));
    const Eigen::Vector3d p = l.shape[seg], q = l.shape[seg + 1];
    const double s = rng.uniform(0.1, 0.9);
    const Eigen::Vector3d c = p + s * (q - p);
    const double u = rng.uniform01();
    const VehicleClass cls = u < 0.7 ? VehicleClass::kCar : u < 0.85 ? VehicleClass::kTruck : u < 0.95 ? VehicleClass::kBus
                                                                                                    : VehicleClass::kBicycle;
    VehicleState v = make_vehicle(static_cast<int>(w.vehicles.size()), cls, c.x(), c.y(), std::atan2(q.y() - p.y(), q.x() - p.x()));
    v.z_m = c.z();
    v.lane = l.id;
    v.speed_mps = rng.uniform(0.0, 12.0);
    OrientedBox2 grown = v.box();
    grown.length_m += 2.0;
    grown.width_m += 0.5;
    bool clash = false;
    for (const auto& o : w.vehicles)
      if (boxes_intersect(grown, o.box())) { clash = true; break; }
    if (!clash) w.vehicles.push_back(v);
  }
  return w;
}

Scene red_light(double collider_distance_m) {
  Scene s;
  s.net = cross_network(100.0, true);
  auto& v = s.world.vehicles;
  // Ego in the inner north-bound lane of the south arm, waiting to turn left at the stop line.
  VehicleState ego = make_vehicle(0, VehicleClass::kCar, 1.6, -12.0, kPi / 2);
  ego.role = Role::kEgo;
  ego.name = "ego";
  ego.lane = "S_in_1";
  // Truck in the outer lane beside and slightly ahead of the ego: it hides the east arm from the ego.
  VehicleState truck = make_vehicle(1, VehicleClass::kTruck, 4.8, -9.0, kPi / 2);
  truck.role = Role::kOccluder;
  truck.name = "occluder";
  truck.lane = "S_in_0";
  // Collider coming from the east in the inner west-bound lane, running the red light.
  VehicleState collider = make_vehicle(2, VehicleClass::kCar, collider_distance_m, 1.6, kPi);
  collider.role = Role::kCollider;
  collider.name = "collider";
  collider.lane = "E_in_1";
  collider.speed_mps = 13.0;
  VehicleState bg1 = make_vehicle(3, VehicleClass::kCar, -1.6, 25.0, -kPi / 2);
  bg1.lane = "N_in_1";
  VehicleState bg2 = make_vehicle(4, VehicleClass::kCar, -30.0, -4.8, 0.0);
  bg2.lane = "W_in_0";
  v = {ego, truck, collider, bg1, bg2};
  return s;
}

Expected<Scene> by_name(const std::string& name, int vehicles, std::uint64_t seed) {
  Scene s;
  if (name == "red_light") return red_light(40.0);
  if (name == "cross") {
    s.net = cross_network(100.0, true);
  } else if (name == "grid") {
    s.net = grid_network(3, 80.0);
  } else {
    return Error{"--synthetic: unknown scene '" + name + "'; expected cross, grid or red_light"};
  }
  s.world = place_vehicles(s.net, vehicles, seed);
  return s;
}

}  // namespace autocast::perception::synthetic
