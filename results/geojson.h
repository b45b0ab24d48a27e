// Geo-referenced export of a stored run (issue 14 item 5): simulation x, y -> WGS84 longitude,
// latitude through the network's <location> (projParameter, netOffset), and the run as GeoJSON
// (RFC 7946) for QGIS / geojson.io: each vehicle's trajectory a LineString with its timestamps,
// each RSU a Point. GeographicLib stays inside geojson.cc.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "results/outcome.h"
#include "results/store.h"
#include "sim/core/status.h"

namespace autocast::results {

struct LonLat {
  double lon_deg = 0.0;
  double lat_deg = 0.0;
};

// Map frame -> WGS84. SUMO's net is projected + netOffset, so projected = map - netOffset, then the
// inverse UTM projection. Only UTM (+proj=utm +zone=N [+south], WGS84) is supported; "!" (no geo
// reference) and any other projection are errors naming the projParameter.
Expected<LonLat> to_wgs84(const GeoReference& geo, double x_m, double y_m);

// WGS84 -> map frame: the forward UTM projection in the network's zone, plus netOffset (the inverse
// of to_wgs84). Errors as to_wgs84's, and for a point the zone's projection cannot take.
struct MapXY {
  double x_m = 0.0;
  double y_m = 0.0;
};
Expected<MapXY> from_wgs84(const GeoReference& geo, double lat_deg, double lon_deg);

struct GeoRun {
  RunRecord run;
  std::optional<RunResult> result;
  std::vector<SeriesRow> series;
  RunExtras extras;
  std::vector<DeliveryRow> deliveries;
};

// A GeoJSON FeatureCollection: one LineString per vehicle of the series (properties: vehicle, role,
// equipped, outcome, run_id, times_s = the time of each vertex), one Point per RSU (role "rsu"), one
// Point per delivered shared object where its sender's track was (role "shared_object"; sender,
// receiver, object, t_s, latency_ms; deliveries stored before schema 9 have no position and are left out).
// Error when the run has no geo reference.
Expected<std::string> geojson(const GeoRun& run);

}  // namespace autocast::results
