// SumoTraffic::read_network (sim/sumo_traffic.h): lanes, junctions and the buildings among SUMO's
// polygons, read through libsumo.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <set>

#include <libsumo/libsumo.h>

#include "sim/sumo_guard.h"
#include "sim/sumo_traffic.h"

namespace autocast::sim {
namespace {

// A polygon's `height` (metres: "12", "12.5", "12 m" as OSM writes it) or `building:levels` value.
std::optional<double> metres(std::string v, bool allow_unit) {
  while (!v.empty() && v.back() == ' ') v.pop_back();
  if (allow_unit && v.size() > 1 && v.back() == 'm') {
    v.pop_back();
    while (!v.empty() && v.back() == ' ') v.pop_back();
  }
  std::size_t lead = 0;
  while (lead < v.size() && v[lead] == ' ') ++lead;
  double x = 0;
  const char* first = v.data() + lead;
  const char* last = v.data() + v.size();
  auto [end, ec] = std::from_chars(first, last, x);
  if (first == last || ec != std::errc() || end != last || !std::isfinite(x) || x < 0) return std::nullopt;
  return x;
}

bool is_building_type(const std::string& type, const std::vector<std::string>& prefixes) {
  for (const auto& p : prefixes)
    if (type.rfind(p, 0) == 0) return true;
  return false;
}

double ring_area(const std::vector<Eigen::Vector2d>& ring) {
  double a = 0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const auto& p = ring[i];
    const auto& q = ring[(i + 1) % ring.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a / 2.0;
}

// A polygon read through libsumo as a Building, or nothing when it is not an occluder (its type, an open
// line, fewer than 3 distinct points, no area, 0 m tall).
Expected<std::optional<Building>> building_of(const std::string& id, const BuildingRules& rules, const std::string& where) {
  if (!is_building_type(libsumo::Polygon::getType(id), rules.types)) return std::optional<Building>{};
  const auto shape = libsumo::Polygon::getShape(id).value;
  std::vector<Eigen::Vector2d> ring;
  for (const auto& p : shape)
    if (ring.empty() || (Eigen::Vector2d(p.x, p.y) - ring.back()).norm() > 1e-6) ring.emplace_back(p.x, p.y);
  // An outline (fill="0") is a building when it closes on itself; a filled polygon is closed by SUMO.
  const bool closed = ring.size() > 1 && (ring.front() - ring.back()).norm() <= 1e-6;
  if (!libsumo::Polygon::getFilled(id) && !closed) return std::optional<Building>{};
  if (closed) ring.pop_back();
  if (ring.size() < 3 || std::abs(ring_area(ring)) < 1e-6) return std::optional<Building>{};
  Building b;
  b.id = id;
  b.footprint = std::move(ring);
  const std::string height = libsumo::Polygon::getParameter(id, "height");
  const std::string levels = libsumo::Polygon::getParameter(id, "building:levels");
  if (!height.empty()) {
    const auto h = metres(height, true);
    if (!h) return Error{where + ": polygon '" + id + "': height = '" + height + "': expected metres >= 0 (e.g. 12 or 12 m)"};
    b.height_m = *h;
  } else if (!levels.empty()) {
    const auto n = metres(levels, false);
    if (!n) return Error{where + ": polygon '" + id + "': building:levels = '" + levels + "': expected a number >= 0"};
    b.height_m = *n * rules.level_height_m;
  } else {
    b.height_m = rules.default_height_m;
  }
  if (b.height_m <= 0) return std::optional<Building>{};
  return std::optional<Building>{std::move(b)};
}

}  // namespace

Expected<RoadNetwork> SumoTraffic::read_network(const BuildingRules& rules) const {
  RoadNetwork net;
  std::optional<Error> bad;
  Status st = guarded("reading the network", [&] {
    for (const auto& id : libsumo::Lane::getIDList()) {
      Lane l;
      l.id = id;
      l.edge = libsumo::Lane::getEdgeID(id);
      l.internal = !id.empty() && id[0] == ':';
      const auto us = id.rfind('_');
      l.index = us == std::string::npos ? 0 : std::atoi(id.c_str() + us + 1);
      for (const auto& p : libsumo::Lane::getShape(id).value)
        l.shape.emplace_back(p.x, p.y, p.z == libsumo::INVALID_DOUBLE_VALUE ? 0.0 : p.z);
      l.width_m = libsumo::Lane::getWidth(id);
      l.speed_limit_mps = libsumo::Lane::getMaxSpeed(id);
      const auto allowed = libsumo::Lane::getAllowed(id);
      l.allows_cars = allowed.empty() || std::find(allowed.begin(), allowed.end(), "passenger") != allowed.end();
      for (const auto& c : libsumo::Lane::getLinks(id)) l.links.push_back({c.approachedLane, c.approachedInternal});
      net.lanes.push_back(std::move(l));
    }
    std::set<std::string> signalled;
    for (const auto& tls : libsumo::TrafficLight::getIDList())
      for (const auto& j : libsumo::TrafficLight::getControlledJunctions(tls)) signalled.insert(j);
    for (const auto& id : libsumo::Junction::getIDList()) {
      Junction j;
      j.traffic_light = signalled.contains(id);
      j.id = id;
      const auto pos = libsumo::Junction::getPosition(id);
      j.center = {pos.x, pos.y};
      for (const auto& p : libsumo::Junction::getShape(id).value) j.outline.emplace_back(p.x, p.y);
      net.junctions.push_back(std::move(j));
    }
    for (const auto& id : libsumo::Polygon::getIDList()) {
      auto b = building_of(id, rules, source_);
      if (!b) {
        bad = b.error();
        return;
      }
      if (*b) net.buildings.push_back(std::move(**b));
    }
    const auto bounds = libsumo::Simulation::getNetBoundary().value;
    if (bounds.size() == 2) {
      net.min_xy = {bounds[0].x, bounds[0].y};
      net.max_xy = {bounds[1].x, bounds[1].y};
    }
  });
  if (!st) return st.error();
  if (bad) return *bad;
  std::sort(net.lanes.begin(), net.lanes.end(), [](const Lane& a, const Lane& b) { return a.id < b.id; });
  std::sort(net.buildings.begin(), net.buildings.end(), [](const Building& a, const Building& b) { return a.id < b.id; });
  return net;
}

}  // namespace autocast::sim
