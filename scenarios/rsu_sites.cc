#include "scenarios/rsu_sites.h"

#include <cmath>
#include <cstdio>

#include "results/geojson.h"
#include "scenarios/sumo_files.h"

namespace autocast::scenarios {

namespace {

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

}  // namespace

Expected<std::vector<RsuSite>> resolve_rsu_sites(const std::vector<RsuItem>& items, const std::string& value,
                                                 const std::filesystem::path& net_file, const std::string& where) {
  const std::string head = where + ": rsu = '" + value + "': item '";
  AC_ASSIGN_OR_RETURN(const NetLocation loc, read_net_location(net_file));
  AC_ASSIGN_OR_RETURN(const std::vector<NetJunction> junctions, read_net_junctions(net_file));
  const std::string net = net_file.filename().string();
  std::vector<RsuSite> out;
  for (const RsuItem& it : items) {
    RsuSite site;
    switch (it.kind) {
      case RsuItem::Kind::kJunction: {
        const NetJunction* j = nullptr;
        for (const NetJunction& c : junctions)
          if (c.id == it.junction) j = &c;
        if (!j) {
          // A few valid ids, traffic lights first (the likely RSU sites).
          std::string some;
          int n = 0;
          for (const bool lights : {true, false})
            for (const NetJunction& c : junctions)
              if ((c.type == "traffic_light") == lights && n < 8) some += (n++ ? ", " : "") + c.id;
          if (static_cast<int>(junctions.size()) > n) some += ", ... (" + std::to_string(junctions.size()) + " in all)";
          return Error{head + it.text + "': no junction '" + it.junction + "' in " + net + " (junctions: " + some +
                       "); expected a junction id, x,y in metres or geo:LAT,LON"};
        }
        site = {j->id, j->x_m, j->y_m};
        break;
      }
      case RsuItem::Kind::kMap:
        site = {"", it.a, it.b};
        break;
      case RsuItem::Kind::kGeo: {
        if (loc.proj == "!" || loc.proj.empty())
          return Error{head + it.text + "': " + net + " has no geo reference (<location projParameter=\"" + loc.proj +
                       "\">); give x,y map coordinates or junction ids"};
        auto xy = results::from_wgs84(results::GeoReference{loc.proj, loc.offset_x_m, loc.offset_y_m}, it.a, it.b);
        if (!xy) return Error{head + it.text + "': " + xy.error().message};
        site = {"", xy->x_m, xy->y_m};
        break;
      }
    }
    // convBoundary: xmin, ymin, xmax, ymax of the network in the map frame.
    if (site.x_m < loc.conv[0] || site.x_m > loc.conv[2] || site.y_m < loc.conv[1] || site.y_m > loc.conv[3])
      return Error{head + it.text + "' at (" + metres(site.x_m) + ", " + metres(site.y_m) + ") is outside the network's boundary (" +
                   metres(loc.conv[0]) + ", " + metres(loc.conv[1]) + ") .. (" + metres(loc.conv[2]) + ", " + metres(loc.conv[3]) +
                   ") (the convBoundary of " + net + ")"};
    // Two RSUs on one spot would both claim the same vehicles (neither is nearer).
    for (std::size_t k = 0; k < out.size(); ++k)
      if (std::hypot(out[k].x_m - site.x_m, out[k].y_m - site.y_m) < 1.0)
        return Error{head + it.text + "' stands where item " + std::to_string(k + 1) + " does (within 1 m); give each RSU once"};
    out.push_back(std::move(site));
  }
  return out;
}

}  // namespace autocast::scenarios
