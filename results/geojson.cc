#include "results/geojson.h"

#include <charconv>
#include <map>
#include <set>
#include <sstream>

#include <GeographicLib/UTMUPS.hpp>
#include <nlohmann/json.hpp>

namespace autocast::results {
namespace {

struct Utm {
  int zone = 0;
  bool north = true;
};

Expected<Utm> parse_proj(const std::string& proj) {
  if (proj == "!" || proj.empty())
    return Error{"the network has no geo reference (<location projParameter=\"" + proj +
                 "\">): GeoJSON needs a geo-referenced network (e.g. netconvert --proj.utm, or an OpenStreetMap import)"};
  Utm u;
  bool is_utm = false;
  std::istringstream in(proj);
  for (std::string tok; in >> tok;) {
    if (tok == "+proj=utm") is_utm = true;
    else if (tok.rfind("+zone=", 0) == 0) {
      const char* b = tok.c_str() + 6;
      auto [end, ec] = std::from_chars(b, tok.c_str() + tok.size(), u.zone);
      if (ec != std::errc() || *end != '\0') u.zone = 0;
    } else if (tok == "+south") u.north = false;
    else if ((tok.rfind("+ellps=", 0) == 0 && tok != "+ellps=WGS84") || (tok.rfind("+datum=", 0) == 0 && tok != "+datum=WGS84"))
      return Error{"projParameter \"" + proj + "\": only the WGS84 ellipsoid is supported (" + tok + ")"};
  }
  if (!is_utm) return Error{"projParameter \"" + proj + "\": only UTM projections (+proj=utm +zone=N) are supported"};
  if (u.zone < GeographicLib::UTMUPS::MINUTMZONE || u.zone > GeographicLib::UTMUPS::MAXUTMZONE || u.zone == 0)
    return Error{"projParameter \"" + proj + "\": expected +zone=1..60"};
  return u;
}

nlohmann::json position(const LonLat& p) { return nlohmann::json::array({p.lon_deg, p.lat_deg}); }

}  // namespace

Expected<LonLat> to_wgs84(const GeoReference& geo, double x_m, double y_m) {
  AC_ASSIGN_OR_RETURN(const Utm u, parse_proj(geo.proj));
  LonLat out;
  try {
    GeographicLib::UTMUPS::Reverse(u.zone, u.north, x_m - geo.offset_x_m, y_m - geo.offset_y_m, out.lat_deg, out.lon_deg);
  } catch (const std::exception& e) {
    return Error{"position (" + std::to_string(x_m) + ", " + std::to_string(y_m) + ") is outside UTM zone " +
                 std::to_string(u.zone) + ": " + e.what()};
  }
  return out;
}

Expected<MapXY> from_wgs84(const GeoReference& geo, double lat_deg, double lon_deg) {
  AC_ASSIGN_OR_RETURN(const Utm u, parse_proj(geo.proj));
  int zone = 0;
  bool north = true;
  double x = 0, y = 0;
  try {
    GeographicLib::UTMUPS::Forward(lat_deg, lon_deg, zone, north, x, y, u.zone);
  } catch (const std::exception& e) {
    return Error{"latitude " + std::to_string(lat_deg) + ", longitude " + std::to_string(lon_deg) + " cannot be projected in UTM zone " +
                 std::to_string(u.zone) + ": " + e.what()};
  }
  if (north != u.north)
    return Error{"latitude " + std::to_string(lat_deg) + " is in the other hemisphere than the network's UTM zone " + std::to_string(u.zone)};
  return MapXY{x + geo.offset_x_m, y + geo.offset_y_m};
}

Expected<std::string> geojson(const GeoRun& r) {
  if (!r.extras.geo) return Error{"run '" + r.run.run_id + "' has no geo reference (only --sumocfg runs store their network's)"};
  const GeoReference& geo = *r.extras.geo;
  AC_TRY(parse_proj(geo.proj));
  const std::string outcome = r.result ? outcome_name(r.result->outcome) : "none";
  // Trajectories by vehicle in first-seen order (the series is ordered by time).
  std::vector<std::string> order;
  std::map<std::string, std::vector<const SeriesRow*>> by_vehicle;
  for (const SeriesRow& s : r.series) {
    auto& rows = by_vehicle[s.actor];
    if (rows.empty()) order.push_back(s.actor);
    rows.push_back(&s);
  }
  const std::set<std::string> equipped(r.extras.equipped.begin(), r.extras.equipped.end());
  nlohmann::json features = nlohmann::json::array();
  for (const std::string& name : order) {
    nlohmann::json coords = nlohmann::json::array(), times = nlohmann::json::array();
    for (const SeriesRow* s : by_vehicle[name]) {
      AC_ASSIGN_OR_RETURN(const LonLat p, to_wgs84(geo, s->x_m, s->y_m));
      coords.push_back(position(p));
      times.push_back(s->t_s);
    }
    // RFC 7946 §3.1.4: a LineString has two or more positions; a vehicle seen once is a Point.
    const bool line = coords.size() >= 2;
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", line ? "LineString" : "Point"}, {"coordinates", line ? coords : coords[0]}}},
                        {"properties",
                         {{"vehicle", name}, {"role", "vehicle"}, {"equipped", equipped.contains(name)}, {"outcome", outcome},
                          {"run_id", r.run.run_id}, {"times_s", times}}}});
  }
  for (const RsuRow& rsu : r.extras.rsus) {
    AC_ASSIGN_OR_RETURN(const LonLat p, to_wgs84(geo, rsu.x_m, rsu.y_m));
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Point"}, {"coordinates", position(p)}}},
                        {"properties", {{"rsu", rsu.rsu}, {"role", "rsu"}, {"equipped", true}, {"outcome", outcome}, {"run_id", r.run.run_id}}}});
  }
  for (const DeliveryRow& d : r.deliveries) {
    if (!d.delivered || !d.x_m || !d.y_m) continue;
    AC_ASSIGN_OR_RETURN(const LonLat p, to_wgs84(geo, *d.x_m, *d.y_m));
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Point"}, {"coordinates", position(p)}}},
                        {"properties",
                         {{"role", "shared_object"}, {"sender", d.sender}, {"receiver", d.receiver}, {"object", d.object},
                          {"t_s", d.t_s}, {"latency_ms", *d.latency_ms}, {"run_id", r.run.run_id}}}});
  }
  const nlohmann::json fc = {{"type", "FeatureCollection"}, {"features", features}};
  return fc.dump() + "\n";
}

}  // namespace autocast::results
