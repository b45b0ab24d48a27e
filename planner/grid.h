// The planner's drivable grid (§4.3.2 "Path Planning"): square cells over a rectangle of the map,
// each knowing which lanes cover it and their directions of travel, plus a per-tick layer of cells
// blocked by tracked and received objects. Moving with a lane is free, against it (the oncoming lane,
// for overtaking) costs extra, across lanes at a steep angle is not allowed outside junction lanes.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "perception/types.h"
#include "planner/reference_path.h"
#include "sim/core/geometry.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"
#include "sim/core/time.h"

namespace autocast::planner {

enum class Travel : std::uint8_t {
  kNone,      // not drivable in this direction (off road, or across the lanes)
  kWith,      // along a lane in its direction of travel
  kOncoming,  // along a lane against its direction of travel
};

// Three discs along the body's axis, at the centre and +-offset_m, that together cover a
// length x width rectangle: each covers a third of the length, so radius = hypot(length / 6,
// width / 2). The planner checks blocked cells at the disc centres and dilates obstacles by the
// radius. Discs of half the width at +-(length - width) / 2 left the body's corners 0.4 m outside
// them, and with corners rounded by the dilation a car cut a truck's rear corner.
struct BodyDiscs {
  double offset_m = 0.0;
  double radius_m = 0.0;
};
BodyDiscs body_discs(double length_m, double width_m);

// How objects are turned into blocked cells.
struct ObstacleParams {
  double ego_half_width_m = 0.9;        // the ego's half width (how far it keeps its centre off the road edge)
  double body_radius_m = 0.9;           // dilation: radius of the discs that cover the ego's body (body_discs)
  double clearance_m = 0.3;             // hard clearance beyond the body radius (the controller's tracking error; planner.clearance_m)
  double margin_m = 0.5;                // clearance zone beyond the hard one: drivable only at a cost
  double speed_uncertainty_mps = 2.0;   // received objects: unknown motion since capture grows the box by age * this
  double moving_speed_mps = 2.5;        // faster objects are left to conflict prediction instead of the grid (planner.moving_speed_mps)
  bool operator==(const ObstacleParams&) const = default;
};

class DrivableGrid {
 public:
  static constexpr int kMaxLanesPerCell = 4;

  DrivableGrid() = default;
  // An empty (undrivable) grid covering [min_xy, max_xy].
  DrivableGrid(Eigen::Vector2d min_xy, Eigen::Vector2d max_xy, double cell_m);
  // Makes this the empty grid over [min_xy, max_xy], reusing its memory (a moving window is rebuilt
  // often: fresh allocations cost more in page faults than the rasterising).
  void reset(Eigen::Vector2d min_xy, Eigen::Vector2d max_xy, double cell_m);
  // Rasterises every car lane of the network (normal and internal) that overlaps [min_xy, max_xy],
  // and marks junction outlines drivable in any direction (turning vehicles use the whole box).
  // Errors if the rectangle is empty or would exceed max_cells.
  static Expected<DrivableGrid> from_network(const RoadNetwork& net, Eigen::Vector2d min_xy, Eigen::Vector2d max_xy,
                                             double cell_m = 0.5, std::int64_t max_cells = 4'000'000);

  // Marks the cells of a lane strip (centre line in driving direction) as drivable in that direction.
  void add_lane(const std::vector<Eigen::Vector2d>& centre_line, double width_m);
  // Marks the cells inside a polygon drivable in every direction.
  void add_open_area(const std::vector<Eigen::Vector2d>& polygon);
  // The planner treats the vehicle as its centre point, so a centre on the road's outermost cells
  // puts half the body off the road (a path squeezed past a parked truck on the kerb side). Makes
  // undrivable every cell whose centre lies within inset_m (plus half a cell) of the road's edge.
  // One-cell gaps between rasterised lanes are not an edge. Returns the cells removed.
  int keep_off_road_edge(double inset_m);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double cell_m() const { return cell_m_; }
  Eigen::Vector2d origin() const { return origin_; }
  bool in_bounds(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_; }
  int index(int ix, int iy) const { return iy * nx_ + ix; }
  // Cell index of a map point, -1 outside the grid (inline: the search calls it for every sample).
  int cell_of(const Eigen::Vector2d& p) const {
    const double fx = (p.x() - origin_.x()) * inv_cell_, fy = (p.y() - origin_.y()) * inv_cell_;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < nx_ && fy < ny_)) return -1;
    return index(static_cast<int>(fx), static_cast<int>(fy));
  }
  Eigen::Vector2d center(int ix, int iy) const;

  bool drivable(int cell) const { return cells_[cell].lanes > 0 || cells_[cell].open; }
  // Blocked: the object dilated (by a disc: rounded corners) by the body radius and clearance (a body
  // disc centred there touches it). In the margin:
  // within margin_m beyond that (or blocked); the search avoids it at a cost.
  bool blocked(int cell) const { return blocked_[cell] >= 2; }
  bool in_margin(int cell) const { return blocked_[cell] >= 1; }
  int lane_count(int cell) const { return cells_[cell].lanes; }
  float lane_heading(int cell, int k) const { return cells_[cell].heading_rad[k]; }
  // Direction class of moving through the cell with heading_rad; tolerance_rad around a lane direction.
  Travel travel(int cell, double heading_rad, double tolerance_rad) const;

  // Obstacle layer.
  void clear_obstacles();
  void block_box(const OrientedBox2& box, bool hard = true);  // cells whose centre is inside the box
  // Cells whose centre is within radius_m of the box (the box grown by a disc: rounded corners).
  void block_box(const OrientedBox2& box, double radius_m, bool hard);
  // Blocks the static objects among tracks (speed below moving_speed_mps), each extrapolated at its
  // velocity over its staleness (shared: age; own: now - last_update) and dilated (by a disc) by the body radius plus
  // the clearance plus, for shared objects, age * speed_uncertainty (blocked), and by the margin beyond that (in_margin).
  void block_tracks(const std::vector<perception::Track>& tracks, Time now, const ObstacleParams& params);
  int blocked_count() const;  // hard-blocked cells

 private:
  struct Cell {
    std::array<float, kMaxLanesPerCell> heading_rad{};
    std::uint8_t lanes = 0;
    bool open = false;  // junction area: any direction is "with"
  };
  Eigen::Vector2d origin_{0, 0};  // lower-left corner of cell (0, 0)
  double cell_m_ = 0.5;
  double inv_cell_ = 2.0;
  int nx_ = 0, ny_ = 0;
  std::vector<Cell> cells_;
  std::vector<std::uint8_t> blocked_;
  std::vector<int> marked_;  // cells of blocked_ above 0 (clear_obstacles resets only these)
  std::vector<char> scratch_;  // keep_off_road_edge's cells to remove
  int hard_blocked_ = 0;     // cells of blocked_ at 2
};

// Cells of a grid over [min_xy, max_xy] (what DrivableGrid's constructor allocates), as a double so
// that a huge area does not overflow.
double grid_cells(Eigen::Vector2d min_xy, Eigen::Vector2d max_xy, double cell_m);

// The network's car lanes (normal and internal) and junction outlines with their bounding boxes: a
// grid over any part of the map is rasterised from it in time proportional to what overlaps that part
// (the planner's moving window is rebuilt from it as the ego drives).
class RoadRaster {
 public:
  RoadRaster() = default;
  explicit RoadRaster(const RoadNetwork& net);
  // The drivable grid over [min_xy, max_xy] (DrivableGrid::from_network). Errors if the rectangle is
  // empty or would exceed max_cells; `advice` ends that message (what the user can change).
  Expected<DrivableGrid> grid(Eigen::Vector2d min_xy, Eigen::Vector2d max_xy, double cell_m, std::int64_t max_cells,
                              const std::string& advice = "use a smaller area or larger cell_m") const;
  // The same into `into`, reusing its memory; `into` is untouched on an error.
  Status fill(DrivableGrid& into, Eigen::Vector2d min_xy, Eigen::Vector2d max_xy, double cell_m, std::int64_t max_cells,
              const std::string& advice = "use a smaller area or larger cell_m") const;

 private:
  struct Strip {
    std::vector<Eigen::Vector2d> line;
    double width_m = 0.0;
    Eigen::Vector2d lo, hi;  // bounding box of every cell centre add_lane can mark
  };
  struct Area {
    std::vector<Eigen::Vector2d> polygon;
    Eigen::Vector2d lo, hi;
  };
  std::vector<Strip> lanes_;
  std::vector<Area> areas_;
};

// Per-cell progress s and lateral offset d relative to the reference path, for cells within
// corridor_m of it (NaN elsewhere). Built once per route; drives the A* heuristic and the
// preference for the reference lane.
class RouteField {
 public:
  RouteField() = default;
  RouteField(const DrivableGrid& grid, const ReferencePath& ref, double corridor_m = 10.0);
  // The field of grid anew, reusing the memory.
  void build(const DrivableGrid& grid, const ReferencePath& ref, double corridor_m = 10.0);
  bool known(int cell) const { return !std::isnan(s_[cell]); }
  float s_m(int cell) const { return s_[cell]; }
  float d_m(int cell) const { return d_[cell]; }
  float heading_rad(int cell) const { return h_[cell]; }
  float half_width_m(int cell) const { return w_[cell]; }
  // (s, d) of an exact map point p inside a known cell: the cell's values corrected by p's offset from
  // the cell centre along and across the path (cells alone would quantise d to +-cell/2).
  Eigen::Vector2d exact_sd(const DrivableGrid& grid, int cell, const Eigen::Vector2d& p) const;

 private:
  std::vector<float> s_, d_, h_, w_, cos_, sin_;
  std::vector<float> best_;  // scratch: distance of each cell's closest segment
};

}  // namespace autocast::planner
