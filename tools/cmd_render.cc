// `autocast render --db FILE --run ID --out FILE.{png,mp4} [--at SECONDS] [--alone] [--sumocfg F] [--view X0,Y0,X1,Y1]`: a bird's-eye view
// of a stored run like the chapter's Fig. 4.6-4.8. Runs are deterministic, so the stored configuration
// is run again step by step and every 100 ms decision interval is recorded: roads, vehicles by role,
// each planning vehicle's visible area and planned path, and the objects the ego holds from others.
// When the database holds the same configuration in the other of Single / AutoCast, both are drawn
// side by side. A PNG shows one moment (closest approach, or --at); an MP4 every decision interval.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tools/render/bev_canvas.h"
#include "results/params.h"
#include "results/store.h"
#include "scenarios/scenario.h"
#include "sim/cooperation.h"
#include "sim/run.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace autocast::tools {
namespace {

namespace fs = std::filesystem;
using perception::BevCanvas;
using perception::Colour;
using perception::Image;
using sim::PlanningAgentView;

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// Re-running a stored run.

// One decision interval of a run.
struct Frame {
  WorldSnapshot world;
  sim::CooperationFrame coop;
};

struct Replay {
  results::RunRecord record;
  results::RunResult result;  // as stored (and reproduced)
  std::vector<Frame> frames;
  RoadNetwork network;
  double closest_time_s = 0.0;
};

// The scenario a stored run ran: the named scenario with every stored parameter applied, checked
// against the stored run id (which hashes exactly these).
// A --sumocfg run is stored under "sumocfg:<folder>/<file name>" and its run id covers the content of
// its files, not their paths: its configuration is given again with --sumocfg (from any folder).
scenarios::Scenario rebuild_scenario(const results::RunRecord& rec, const std::string& sumocfg) {
  constexpr std::string_view kSumocfg = "sumocfg:";
  const bool from_sumocfg = rec.scenario.rfind(kSumocfg, 0) == 0;
  if (from_sumocfg && sumocfg.empty())
    fail(Error{"run " + rec.run_id + " ran the SUMO configuration '" + rec.scenario.substr(kSumocfg.size()) +
               "': give its path with --sumocfg FILE"});
  if (!from_sumocfg && !sumocfg.empty())
    fail(Error{"--sumocfg " + sumocfg + ": run " + rec.run_id + " ran scenario '" + rec.scenario + "', not a SUMO configuration"});
  auto sc = from_sumocfg ? scenarios::sumocfg_scenario(sumocfg, {}) : scenarios::load_scenario(rec.scenario);
  if (!sc) fail(Error{"run " + rec.run_id + ": scenario '" + rec.scenario + "' cannot be loaded: " + sc.error().message});
  // The files' contents must be the run's: name the ones that differ from what it read.
  if (!rec.inputs.empty() && rec.inputs != sc->inputs) {
    std::string differ;
    for (std::size_t k = 0; k < std::max(rec.inputs.size(), sc->inputs.size()); ++k) {
      const bool same = k < rec.inputs.size() && k < sc->inputs.size() && rec.inputs[k].role == sc->inputs[k].role &&
                        rec.inputs[k].digest == sc->inputs[k].digest;
      if (!same) differ += (differ.empty() ? "" : ", ") + (k < sc->inputs.size() ? sc->inputs[k].path : rec.inputs[k].path);
    }
    fail(Error{(from_sumocfg ? "--sumocfg " + sumocfg : "scenario " + rec.scenario) + ": not the files run " + rec.run_id +
               " read (" + differ + " differ from its stored inputs)"});
  }
  const auto params = take(results::flatten_params(rec.params_json));
  const std::string where = "params_json of run " + rec.run_id;
  for (const auto& [key, value] : params)
    if (auto st = sc->params.set_text(key, value.text, where); !st) fail(st.error());
  if (auto st = sc->resolve(where); !st) fail(st.error());
  if (sim::run_id(*sc) != rec.run_id)
    fail(Error{"run " + rec.run_id + ": its stored parameters rebuild run id " + sim::run_id(*sc) +
               "; the scenario files or the parameter schema changed since it ran"});
  return std::move(*sc);
}

bool same_distance(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return std::isinf(a) && std::isinf(b);
  return std::abs(a - b) <= 1e-6;
}

Replay replay(const results::RunRecord& rec, const results::RunResult& stored, const std::string& sumocfg) {
  const scenarios::Scenario sc = rebuild_scenario(rec, sumocfg);
  Replay r;
  r.record = rec;
  r.result = stored;
  auto run = sim::ScenarioRun::start(sc);
  if (!run) fail(run.error(), 1);
  sim::ScenarioRun& sr = **run;
  r.network = sr.network();
  // A frame per decision interval; mode none has no cooperation loop and is sampled every 100 ms.
  constexpr std::int64_t kSampleNs = 100'000'000;
  while (!sr.finished()) {
    if (auto st = sr.step(); !st) fail(st.error(), 1);
    sim::CooperationFrame f = sr.frame();
    const bool decided = f.time.ns >= 0 ? (r.frames.empty() || f.time != r.frames.back().coop.time)
                                        : sr.world().time.ns % kSampleNs == 0;
    if (decided) r.frames.push_back({sr.world(), std::move(f)});
  }
  if (r.frames.empty() || r.frames.back().world.time != sr.world().time) r.frames.push_back({sr.world(), sr.frame()});
  const sim::RunOutput out = sr.finish();
  r.closest_time_s = sr.metrics().closest_time_s().value_or(r.frames.back().world.time.seconds());
  if (out.result.outcome != stored.outcome || !same_distance(out.result.closest_distance_m, stored.closest_distance_m)) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "run %s does not reproduce: stored %s, closest %.3f m; re-run gives %s, closest %.3f m",
                  rec.run_id.c_str(), results::outcome_name(stored.outcome), stored.closest_distance_m,
                  results::outcome_name(out.result.outcome), out.result.closest_distance_m);
    fail(Error{buf}, 1);
  }
  return r;
}

// The run of the same configuration in the counterpart mode (Single <-> AutoCast, or Oracle -> Single).
std::optional<results::OutcomeRow> find_partner(const std::vector<results::OutcomeRow>& rows, const results::RunRecord& rec) {
  const std::string key = take(results::canonical_params(rec.params_json, {"mode"}));
  const std::vector<std::string> wanted =
      rec.mode == "single" ? std::vector<std::string>{"autocast", "oracle"} : std::vector<std::string>{"single"};
  for (const auto& mode : wanted)
    for (const auto& row : rows) {
      if (row.run.mode != mode || row.run.scenario != rec.scenario || row.run.status != results::RunStatus::kOk) continue;
      auto other = results::canonical_params(row.run.params_json, {"mode"});
      if (other && *other == key) return row;
    }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// Drawing.

namespace palette {
constexpr Colour kBackground{236, 236, 230};
constexpr Colour kRoad{150, 150, 152};
constexpr Colour kLaneEdge{205, 205, 205};
constexpr Colour kBuilding{196, 170, 132};
constexpr Colour kEgo{20, 20, 20};
constexpr Colour kCollider{215, 30, 30};
constexpr Colour kOccluder{240, 140, 20};
constexpr Colour kBackgroundCar{90, 120, 170};
constexpr Colour kEgoArea{60, 190, 80};
constexpr Colour kColliderArea{240, 110, 110};
constexpr Colour kEgoPath{0, 110, 255};
constexpr Colour kColliderPath{200, 0, 60};
constexpr Colour kTrack{0, 120, 40};
constexpr Colour kShared{190, 0, 210};
constexpr Colour kText{25, 25, 25};
constexpr Colour kHeader{250, 250, 248};
constexpr Colour kGap{255, 255, 255};
}  // namespace palette

Colour role_colour(Role r) {
  switch (r) {
    case Role::kEgo: return palette::kEgo;
    case Role::kCollider: return palette::kCollider;
    case Role::kOccluder: return palette::kOccluder;
    case Role::kBackground: return palette::kBackgroundCar;
  }
  return palette::kBackgroundCar;
}

std::string mode_title(const results::RunRecord& rec) {
  if (rec.mode == "single") return "Single (own sensors only)";
  if (rec.mode == "autocast") {
    const auto p = take(results::flatten_params(rec.params_json));
    const auto it = p.find("scheduler");
    return "AutoCast (" + (it != p.end() ? it->second.text : std::string("default")) + " scheduler)";
  }
  if (rec.mode == "oracle") return "Oracle (every relevant object, instantly)";
  return "None (scripted actors, no perception)";
}

std::size_t nearest_frame(const Replay& r, double t_s) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < r.frames.size(); ++i)
    if (std::abs(r.frames[i].world.time.seconds() - t_s) < std::abs(r.frames[best].world.time.seconds() - t_s)) best = i;
  return best;
}

struct View {
  Eigen::Vector2d min_xy, max_xy;
  double mpp = 0.2;
};

// The rectangle around every scenario actor (not the background stream) over both runs, padded. A
// SUMO configuration's run has no actors: the rectangle around every vehicle of the frames drawn
// (`moment`: the PNG's time; none: every frame). `given`: --view, used as it is.
View choose_view(const std::vector<const Replay*>& replays, std::optional<double> moment,
                 const std::optional<std::array<double, 4>>& given) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const bool background : {false, true}) {
    for (const Replay* r : replays)
      for (const Frame& f : r->frames) {
        if (background && moment && &f != &r->frames[nearest_frame(*r, *moment)]) continue;
        for (const auto& v : f.world.vehicles) {
          if ((v.role == Role::kBackground) != background) continue;
          for (const auto& c : v.box().corners()) {
            lo = lo.cwiseMin(c);
            hi = hi.cwiseMax(c);
          }
        }
      }
    if (lo.x() <= hi.x()) break;
  }
  if (given) {
    lo = {(*given)[0], (*given)[1]};
    hi = {(*given)[2], (*given)[3]};
  }
  if (lo.x() > hi.x()) lo = hi = Eigen::Vector2d(0, 0);
  constexpr double kPadM = 15.0, kMinSideM = 70.0;
  if (!given) {
    lo -= Eigen::Vector2d(kPadM, kPadM);
    hi += Eigen::Vector2d(kPadM, kPadM);
  }
  // Sides of at least kMinSideM, and a panel no narrower than 0.9 of its height (room for the header)
  // nor flatter than a third of its width.
  auto widen = [&](int k, double side) {
    if (hi[k] - lo[k] >= side) return;
    const double mid = (hi[k] + lo[k]) / 2;
    lo[k] = mid - side / 2;
    hi[k] = mid + side / 2;
  };
  for (int k = 0; k < 2; ++k) widen(k, kMinSideM);
  widen(0, 0.9 * (hi.y() - lo.y()));
  widen(1, (hi.x() - lo.x()) / 3);
  constexpr double kLongSidePx = 860.0;
  View v{lo, hi, std::max((hi - lo).maxCoeff() / kLongSidePx, 0.05)};
  return v;
}

void draw_roads(BevCanvas& c, const RoadNetwork& net) {
  for (const auto& j : net.junctions) c.fill_polygon(j.outline, palette::kRoad);
  for (const auto& l : net.lanes)
    for (std::size_t i = 0; i + 1 < l.shape.size(); ++i) {
      const Eigen::Vector2d p = l.shape[i].head<2>(), q = l.shape[i + 1].head<2>();
      if ((q - p).norm() < 1e-9) continue;
      const Eigen::Vector2d d = (q - p).normalized();
      const Eigen::Vector2d n(-d.y() * l.width_m / 2, d.x() * l.width_m / 2);
      const std::vector<Eigen::Vector2d> quad = {p + n, p - n, q - n, q + n};
      c.fill_polygon(quad, palette::kRoad);
    }
  // Lane edges after all fills, so neighbouring lanes do not paint over them: solid at the sides of
  // an edge, dashed between its lanes; junction lanes have none (the outline is enough).
  std::map<std::string, int> lanes_of_edge;
  for (const auto& l : net.lanes) lanes_of_edge[l.edge] = std::max(lanes_of_edge[l.edge], l.index + 1);
  for (const auto& l : net.lanes) {
    if (l.internal || l.shape.size() < 2) continue;
    std::vector<Eigen::Vector2d> left, right;
    for (std::size_t i = 0; i < l.shape.size(); ++i) {
      const Eigen::Vector2d o = l.shape[i == 0 ? 0 : i - 1].head<2>();
      const Eigen::Vector2d q = l.shape[std::min(i + 1, l.shape.size() - 1)].head<2>();
      const Eigen::Vector2d d = (q - o).norm() > 1e-9 ? (q - o).normalized() : Eigen::Vector2d(1, 0);
      const Eigen::Vector2d n(-d.y() * l.width_m / 2, d.x() * l.width_m / 2);
      left.push_back(l.shape[i].head<2>() + n);
      right.push_back(l.shape[i].head<2>() - n);
    }
    const bool leftmost = l.index + 1 == lanes_of_edge[l.edge];
    c.polyline(left, palette::kLaneEdge, leftmost ? 2 : 1, false, leftmost ? perception::Stroke::kSolid : perception::Stroke::kDashed);
    if (l.index == 0) c.polyline(right, palette::kLaneEdge, 2);
  }
  for (const auto& b : net.buildings) c.fill_polygon(b.footprint, palette::kBuilding);
}

const VehicleState* find_actor(const WorldSnapshot& w, const std::string& name) {
  for (const auto& v : w.vehicles)
    if (v.name == name) return &v;
  return nullptr;
}

double gap_now_m(const WorldSnapshot& w) {
  const VehicleState* e = find_actor(w, "ego");
  const VehicleState* c = find_actor(w, "collider");
  return e && c ? box_distance(e->box(), c->box()) : std::numeric_limits<double>::infinity();
}

std::string outcome_line(const results::RunResult& r) {
  std::string line = std::string("outcome: ") + results::outcome_name(r.outcome);
  const auto add = [&](const char* fmt, double v) {
    if (!std::isfinite(v)) return;
    char part[64];
    std::snprintf(part, sizeof part, fmt, v);
    line += part;
  };
  if (r.crash_time_s) add(" at %.2f s", *r.crash_time_s);
  add(",  closest %.2f m", r.closest_distance_m);
  add(",  min TTC %.2f s", r.min_ttc_s);
  add(",  PET %.2f s", r.pet_s);
  return line;
}

constexpr int kHeaderPx = 78;

Image draw_panel(const Replay& r, const Frame& f, const View& view, bool last_frame) {
  BevCanvas map = take(BevCanvas::map(view.min_xy, view.max_xy, view.mpp, palette::kBackground));
  draw_roads(map, r.network);
  // Visible areas: the collider's under the ego's.
  for (Role role : {Role::kCollider, Role::kEgo})
    for (const auto& a : f.coop.agents) {
      if (a.role != role) continue;
      const bool ego = role == Role::kEgo;
      map.fill_polygon(a.visible_area, ego ? palette::kEgoArea : palette::kColliderArea, ego ? 0.3 : 0.16);
      map.polyline(a.visible_area, ego ? palette::kEgoArea : palette::kColliderArea, 1, true,
                   ego ? perception::Stroke::kSolid : perception::Stroke::kDashed);
    }
  for (const auto& a : f.coop.agents) {
    const bool ego = a.role == Role::kEgo;
    map.polyline(a.planned_path, ego ? palette::kEgoPath : palette::kColliderPath, 2, false,
                 ego ? perception::Stroke::kSolid : perception::Stroke::kDashed);
  }
  // Shared objects held by the ego: filled under the vehicles, outlined over them, so a received
  // copy of a vehicle shows around the vehicle itself.
  const PlanningAgentView* ego = nullptr;
  for (const auto& a : f.coop.agents)
    if (a.role == Role::kEgo) ego = &a;
  if (ego)
    for (const auto& o : ego->received) map.fill_box(o.box, palette::kShared, 0.4);
  for (const auto& v : f.world.vehicles) {
    map.fill_box(v.box(), role_colour(v.role));
    map.outline_box(v.box(), {255, 255, 255}, 1);
    // Heading: a light bar across the front quarter.
    const Eigen::Vector2d fwd(std::cos(v.pose.heading_rad), std::sin(v.pose.heading_rad));
    const Eigen::Vector2d side(-fwd.y(), fwd.x());
    const Eigen::Vector2d front = v.pose.position() + fwd * (v.length_m * 0.3);
    const std::vector<Eigen::Vector2d> bar = {front + side * (v.width_m * 0.35), front - side * (v.width_m * 0.35)};
    map.polyline(bar, {235, 235, 235}, 2);
  }
  // Each planning vehicle's LiDAR: the origin of its visible area.
  for (const auto& a : f.coop.agents) map.dot(a.sensor, 3, a.role == Role::kEgo ? palette::kEgoArea : palette::kColliderArea);
  if (ego) {
    for (const auto& b : ego->own_tracks) map.outline_box(b, palette::kTrack, 1);
    for (const auto& o : ego->received) {
      map.outline_box(o.box, palette::kShared, 2);
      // Arrived in this interval: a line from the sender to what it sent.
      if (o.age_s < 0.05)
        if (const VehicleState* s = find_actor(f.world, o.sender)) {
          const std::vector<Eigen::Vector2d> link = {s->pose.position(), o.box.center};
          map.polyline(link, palette::kShared, 1, false, perception::Stroke::kDashed);
        }
    }
  }
  // Names (the ego's to its left, the others' to their right) and shared-object captions, each moved
  // down a line until it overlaps no earlier one (vehicles often stop side by side).
  struct Caption {
    Eigen::Vector2d at;
    std::string text;
    Colour colour;
    bool left;
  };
  std::vector<Caption> captions;
  for (const auto& v : f.world.vehicles)
    if (v.role != Role::kBackground) captions.push_back({v.pose.position(), v.name, palette::kText, v.role == Role::kEgo});
  if (ego)
    for (const auto& o : ego->received) {
      char buf[80];
      std::snprintf(buf, sizeof buf, "from %s (%.0f ms)", o.sender.c_str(), o.age_s * 1e3);
      captions.push_back({o.box.center, buf, palette::kShared, false});
    }
  constexpr double kCaptionScale = 0.42;
  std::vector<std::array<int, 4>> taken;  // x0, y0, x1, y1
  for (const auto& c : captions) {
    const int w = perception::text_width_px(c.text, kCaptionScale), h = perception::text_height_px(c.text, kCaptionScale) + 4;
    const Eigen::Vector2i p = map.to_pixel(c.at);
    const int x = c.left ? p.x() - 9 - w : p.x() + 9;
    int y = p.y() - 9;
    for (int tries = 0; tries < 6; ++tries) {
      const bool overlaps = std::any_of(taken.begin(), taken.end(), [&](const auto& r) {
        return x < r[2] && r[0] < x + w && y - h < r[3] && r[1] < y;
      });
      if (!overlaps) break;
      y += h;
    }
    taken.push_back({x, y - h, x + w, y});
    map.text(x, y, c.text, c.colour, kCaptionScale, 1, Colour{255, 255, 255});
  }
  map.rect(8, map.height() - 30, 190, map.height() - 6, palette::kHeader, true, 0.8);
  map.scale_bar(16, map.height() - 12, 80, palette::kText);

  BevCanvas header = take(BevCanvas::pixels(map.width(), kHeaderPx, palette::kHeader));
  header.text(10, 24, mode_title(r.record) + "   " + r.record.scenario, palette::kText, 0.62, 2);
  char line[200];
  const double gap = gap_now_m(f.world);
  const int n = std::snprintf(line, sizeof line, "t = %5.2f s", f.world.time.seconds());
  if (std::isfinite(gap)) std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), "   ego-collider gap %.1f m", gap);
  header.text(10, 46, line, palette::kText, 0.5, 1);
  const std::string outcome = outcome_line(r.result) + (last_frame ? "   (run ended)" : "");
  header.text(10, 68, outcome, r.result.outcome == results::Outcome::kSafe ? Colour{0, 110, 40} : Colour{190, 0, 0}, 0.5, 1);
  return perception::stacked({header.image(), map.image()}, 0, palette::kGap);
}

enum class Swatch { kBox, kArea, kLine, kDashed, kOutline };
struct LegendEntry {
  Swatch swatch;
  Colour colour;
  std::string text;
};

Image draw_legend(int width) {
  const std::vector<LegendEntry> entries = {
      {Swatch::kBox, palette::kEgo, "ego"},
      {Swatch::kBox, palette::kCollider, "collider"},
      {Swatch::kBox, palette::kOccluder, "occluder / parked"},
      {Swatch::kBox, palette::kBackgroundCar, "background traffic"},
      {Swatch::kArea, palette::kEgoArea, "ego's visible area (own LiDAR)"},
      {Swatch::kArea, palette::kColliderArea, "collider's visible area"},
      {Swatch::kOutline, palette::kTrack, "ego's own tracks"},
      {Swatch::kBox, palette::kShared, "shared object held by the ego (sender, age)"},
      {Swatch::kLine, palette::kEgoPath, "ego's planned path"},
      {Swatch::kDashed, palette::kColliderPath, "collider's planned path"},
  };
  constexpr int kRowPx = 24, kSwatchPx = 26, kPadPx = 10, kSpacingPx = 22;
  constexpr double kScale = 0.45;
  // Lay out left to right, wrapping rows.
  std::vector<std::pair<int, int>> at;
  int x = kPadPx, row = 0;
  for (const auto& e : entries) {
    const int w = kSwatchPx + 6 + perception::text_width_px(e.text, kScale);
    if (x + w > width - kPadPx && x > kPadPx) {
      x = kPadPx;
      ++row;
    }
    at.emplace_back(x, row);
    x += w + kSpacingPx;
  }
  BevCanvas c = take(BevCanvas::pixels(width, (row + 1) * kRowPx + 2 * 6, palette::kHeader));
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const auto& e = entries[i];
    const int x0 = at[i].first, y = 6 + at[i].second * kRowPx + kRowPx / 2;
    switch (e.swatch) {
      case Swatch::kBox: c.rect(x0, y - 6, x0 + kSwatchPx, y + 6, e.colour); break;
      case Swatch::kArea: c.rect(x0, y - 7, x0 + kSwatchPx, y + 7, e.colour, true, 0.45); break;
      case Swatch::kOutline: c.rect(x0, y - 6, x0 + kSwatchPx, y + 6, e.colour, false); break;
      case Swatch::kLine:
      case Swatch::kDashed: {
        const std::vector<Eigen::Vector2d> seg = {Eigen::Vector2d(x0, y), Eigen::Vector2d(x0 + kSwatchPx, y)};
        if (e.swatch == Swatch::kLine) {
          c.polyline(seg, e.colour, 2);
        } else {
          const std::vector<Eigen::Vector2d> a = {Eigen::Vector2d(x0, y), Eigen::Vector2d(x0 + 10, y)};
          const std::vector<Eigen::Vector2d> b = {Eigen::Vector2d(x0 + 16, y), Eigen::Vector2d(x0 + kSwatchPx, y)};
          c.polyline(a, e.colour, 2);
          c.polyline(b, e.colour, 2);
        }
        break;
      }
    }
    c.text(x0 + kSwatchPx + 6, y + 5, e.text, palette::kText, kScale);
  }
  return c.image();
}

// Panels next to each other, or one above the other when the view is much wider than tall.
Image compose(const std::vector<Image>& panels, const View& view) {
  const Eigen::Vector2d size = view.max_xy - view.min_xy;
  const bool wide = size.x() > 1.6 * size.y();
  Image row = wide ? perception::stacked(panels, 6, palette::kGap) : perception::side_by_side(panels, 6, palette::kGap);
  return perception::even_sized(perception::stacked({row, draw_legend(row.width)}, 2, palette::kGap), palette::kGap);
}

// ---------------------------------------------------------------------------------------------
// The command.

struct RenderArgs {
  std::string db;
  std::string run;
  std::string out;
  double at_s = -1.0;
  bool at_given = false;
  bool alone = false;
  std::string sumocfg;  // the configuration of a --sumocfg run
  std::string view;     // "XMIN,YMIN,XMAX,YMAX" in map metres
};

std::optional<std::array<double, 4>> parse_view(const std::string& text) {
  if (text.empty()) return std::nullopt;
  std::array<double, 4> v{};
  std::size_t from = 0;
  for (int k = 0; k < 4; ++k) {
    const std::size_t comma = k < 3 ? text.find(',', from) : text.size();
    const std::string part = comma == std::string::npos ? "" : text.substr(from, comma - from);
    char* end = nullptr;
    v[static_cast<std::size_t>(k)] = part.empty() ? 0.0 : std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v[static_cast<std::size_t>(k)]))
      fail(Error{"--view '" + text + "': expected XMIN,YMIN,XMAX,YMAX in map metres"});
    from = comma + 1;
  }
  if (!(v[0] < v[2] && v[1] < v[3])) fail(Error{"--view '" + text + "': expected XMIN < XMAX and YMIN < YMAX"});
  return v;
}

void render_command(const RenderArgs& a) {
  const fs::path out(a.out);
  // Before the replay, which takes seconds: a folder, the database or another SQLite file is refused.
  if (auto st = check_output_path("--out", a.out, {a.db, a.sumocfg}, Overwrite::kPlainFiles); !st) fail("render", st.error());
  const std::string ext = out.extension().string();
  if (ext != ".png" && ext != ".mp4")
    fail(Error{"--out '" + a.out + "': unsupported extension '" + ext + "'; expected .png or .mp4"});
  if (a.at_given && ext == ".mp4") fail(Error{"--at " + seconds_text(a.at_s) + ": only for a .png (an .mp4 shows the whole run)"});
  if (a.at_given && !(a.at_s >= 0)) fail(Error{"--at " + seconds_text(a.at_s) + ": expected seconds >= 0"});

  const auto given_view = parse_view(a.view);
  auto store = take(results::Store::open(a.db, results::Store::Mode::kReadOnly));
  const results::RunRecord rec = take(store.load_run(a.run));
  if (rec.status != results::RunStatus::kOk) fail(Error{"run " + rec.run_id + " failed (" + rec.error + "): nothing to render"});
  const auto outcomes = take(store.load_outcomes());
  const auto row = std::find_if(outcomes.begin(), outcomes.end(), [&](const auto& o) { return o.run.run_id == rec.run_id; });
  if (row == outcomes.end()) fail(Error{"run " + rec.run_id + " in '" + a.db + "' has no outcome"});
  std::vector<results::OutcomeRow> runs = {*row};
  if (!a.alone)
    if (auto partner = find_partner(outcomes, rec)) runs.push_back(*partner);
  for (const auto& r : runs)
    if (r.run.program_version != sim::program_version())
      fail(Error{"run " + r.run.run_id + " was stored by autocast " + r.run.program_version + "; this is " +
                 sim::program_version() + ": re-run it with this version to render it"});
  // Single on the left.
  std::stable_sort(runs.begin(), runs.end(), [](const auto& x, const auto& y) { return (x.run.mode == "single") > (y.run.mode == "single"); });

  // libsumo runs one simulation per process: one replay after the other.
  std::vector<Replay> replays;
  for (const auto& r : runs) replays.push_back(replay(r.run, r.result, a.sumocfg));
  PendingFile tmp(out);  // after the replays, so its SIGINT/SIGTERM cleanup is the last handler installed
  const Replay& primary = *std::find_if(replays.begin(), replays.end(), [&](const Replay& r) { return r.record.run_id == rec.run_id; });
  std::vector<const Replay*> all;
  for (const auto& r : replays) all.push_back(&r);

  if (ext == ".png") {
    const double end_s = primary.frames.back().world.time.seconds();
    if (a.at_given && a.at_s > end_s + 0.05)
      fail(Error{"--at " + seconds_text(a.at_s) + ": run " + rec.run_id + " ends at " + seconds_text(end_s) + " s"});
    const double t = a.at_given ? a.at_s : primary.closest_time_s;
    const View view = choose_view(all, t, given_view);
    std::vector<Image> panels;
    for (const auto& r : replays) {
      const std::size_t i = nearest_frame(r, t);
      panels.push_back(draw_panel(r, r.frames[i], view, i + 1 == r.frames.size()));
    }
    const Image img = compose(panels, view);
    if (auto st = perception::write_png(tmp.path(), img); !st) fail(st.error(), 1);
    if (auto st = tmp.commit(); !st) fail("render", st.error(), 1);
    std::printf("wrote %s: %d x %d, %zu panel(s), t = %.2f s (%s)\n", a.out.c_str(), img.width, img.height, panels.size(), t,
                a.at_given ? "--at" : "closest approach");
    return;
  }
  const View view = choose_view(all, std::nullopt, given_view);
  std::size_t frames = 0;
  for (const auto& r : replays) frames = std::max(frames, r.frames.size());
  std::optional<perception::Mp4Writer> video;
  for (std::size_t i = 0; i < frames; ++i) {
    std::vector<Image> panels;
    for (const auto& r : replays) {
      const std::size_t k = std::min(i, r.frames.size() - 1);
      panels.push_back(draw_panel(r, r.frames[k], view, k + 1 == r.frames.size()));
    }
    const Image img = compose(panels, view);
    if (!video) video.emplace(take(perception::Mp4Writer::open(tmp.path(), img.width, img.height, 10.0), 1));
    if (auto st = video->add(img); !st) fail(st.error(), 1);
  }
  if (auto st = video->close(); !st) fail(st.error(), 1);
  if (auto st = tmp.commit(); !st) fail("render", st.error(), 1);
  std::printf("wrote %s: %zu frames at 10 fps (one per 100 ms decision interval, codec %s), %zu panel(s)\n", a.out.c_str(),
              frames, video->codec().c_str(), replays.size());
}

}  // namespace

void add_render_command(CLI::App& app) {
  static RenderArgs args;
  auto* cmd = app.add_subcommand("render", "Bird's-eye PNG or MP4 of a stored run (Single and AutoCast side by side when both exist)");
  cmd->add_option("--db", args.db, "SQLite results file")->required();
  cmd->add_option("--run", args.run, "run id (see `autocast runs`)")->required();
  cmd->add_option("--out", args.out, "output file: .png (one moment) or .mp4 (one frame per 100 ms)")->required();
  cmd->add_option("--at", args.at_s, "PNG: the moment in seconds (default: closest ego-collider approach)");
  cmd->add_flag("--alone", args.alone, "draw only this run, even when its Single/AutoCast counterpart is stored");
  cmd->add_option("--sumocfg", args.sumocfg, "the SUMO configuration of a --sumocfg run (the store keeps only its file name)");
  cmd->add_option("--view", args.view,
                  "XMIN,YMIN,XMAX,YMAX: the map rectangle to draw, metres (default: around the scenario's actors; a --sumocfg run: around every vehicle)");
  cmd->callback([cmd] {
    args.at_given = cmd->count("--at") > 0;
    render_command(args);
  });
}

}  // namespace autocast::tools
