// Roadway-object extraction as AutoCast §4.3.1 describes it: a fine bird's-eye occupancy grid over the
// LiDAR frame, each cell labelled empty / ground only / above ground, cells restricted to drivable space
// from the lanes; contiguous above-ground cells form one object (OpenCV connected components, oriented
// box by L-shape fitting, fit_box), which keeps its points and payload size (points x bytes per point).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "perception/types.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"

namespace autocast::perception {

// Drivable space and road height rasterised once from the lanes and junctions of a network.
class DrivableMap {
 public:
  // cell_m: raster resolution; margin_m widens every lane on both sides (kerb tolerance).
  static Expected<DrivableMap> build(const RoadNetwork& net, double cell_m = 0.25, double margin_m = 0.3);
  bool drivable(double x_m, double y_m) const { return drivable_at(cell(x_m, y_m)); }
  // Road surface height at (x, y): the lane's z where drivable, the network's lowest z elsewhere.
  double ground_z(double x_m, double y_m) const { return ground_z_at(cell(x_m, y_m)); }
  // The raster cell holding (x, y), -1 outside; one look-up serves both queries of a point.
  std::ptrdiff_t cell(double x_m, double y_m) const;
  bool drivable_at(std::ptrdiff_t cell) const { return cell >= 0 && mask_[static_cast<std::size_t>(cell)] != 0; }
  double ground_z_at(std::ptrdiff_t cell) const { return cell >= 0 ? z_[static_cast<std::size_t>(cell)] : base_z_; }
  // True when every cell's road height equals the height outside (a flat network): ground_z is then
  // one number, and extraction skips the per-point look-up.
  bool flat() const { return flat_; }
  double base_z() const { return base_z_; }
  double cell_m() const { return cell_m_; }
  Eigen::Vector2d origin() const { return origin_; }
  int width() const { return w_; }
  int height() const { return h_; }
  const std::vector<std::uint8_t>& mask() const { return mask_; }  // row-major, row = y

 private:
  double cell_m_ = 0.25, inv_cell_ = 4.0;
  Eigen::Vector2d origin_{0, 0};
  int w_ = 0, h_ = 0;
  double base_z_ = 0.0;
  bool flat_ = true;
  std::vector<std::uint8_t> mask_;
  std::vector<float> z_;
};

enum class CellState : std::uint8_t { kUnknown = 0, kGround = 1, kObject = 2 };

// A square window of cells around a sensor, axis-aligned in the map frame.
struct OccupancyGrid {
  Eigen::Vector2d origin{0, 0};  // map-frame corner of cell (0, 0)
  double cell_m = 0.4;
  int size = 0;                  // cells per side
  std::vector<CellState> cells;  // row-major, row = y
  std::vector<std::uint8_t> drivable;  // per cell, filled when the grid is returned to a caller

  bool index(const Eigen::Vector2d& p, int& col, int& row) const;
  CellState at(int col, int row) const { return cells[static_cast<std::size_t>(row) * size + col]; }
  // Marks cells under these map-frame points as object cells (fusion of received clouds).
  void mark_objects(std::span<const Eigen::Vector3f> points_world);
};

struct ExtractionConfig {
  double cell_m = 0.4;               // BEV cell edge (sub-metre, §4.4); AutoCast's CARLA runs used 0.5
  double half_extent_m = 70.0;       // grid covers +-this around the sensor (the run sets its LiDAR's range)
  double ground_clearance_m = 0.3;   // points this far above the road are "above ground"
  double max_height_m = 5.0;         // above this over the road: overhangs, not roadway objects
  int min_points = 3;                // smaller components are noise
  // Components separated by at most 2 * merge_gap_cells empty cells join one object (morphological
  // closing before labelling): the sparse rings on a roof or a tailgate would otherwise split one
  // vehicle into several objects. Vehicles in adjacent lanes (~1.4 m apart) stay apart at 0.4 m cells.
  int merge_gap_cells = 1;
  // A component with at most fragment_points points within fragment_gap_m of a larger one joins it: a
  // face seen at grazing incidence gets one column of points per ~1-2 m and would stand apart.
  int fragment_points = 30;
  double fragment_gap_m = 1.0;
  // A component beyond an end of an elongated one (length >= 2 x width), on its axis and at most
  // along_gap_m away, joins it: at grazing incidence consecutive LiDAR columns land 2 az / sin(incidence)
  // apart along a vehicle's side (0.4 deg at 60 m and 16 deg incidence: 1.5 m) and split the side into
  // pieces in a line. Vehicles queued bumper to bumper closer than this merge (the red-light trucks
  // keep 2 m); vehicles side by side are not on each other's axis and stay apart.
  double along_gap_m = 1.5;
  // A box thinner than this (one face seen) is widened to it away from the sensor, where the unseen
  // body must be: its centre then moves towards the vehicle's (1.5 m: narrower than any car).
  double min_width_m = 1.5;
  // An object whose points reach tall_height_m above the road is taller than any car (a van, a
  // truck, a bus): when less than tall_min_length_m of it is in view (its rear seen from behind), its
  // box reaches that far away from the sensor. A planner that took a truck's rear face for a 1.5 m deep
  // object pulled out to go round it and was caught at its corner when the rest came into view.
  // 2.2 m, or 0.1 m over the sensor's height when that is lower: a car-roof sensor (2 m) sees no
  // higher than 2.17 m on a face 5 m ahead (HDL-64E's +2 degree top beam); 8 m: the shortest rigid trucks are 7-8 m long (a van is overestimated, on
  // the safe side); 0 disables.
  double tall_height_m = 2.2;
  double tall_min_length_m = 8.0;
  double tall_face_low_m = 1.0;      // ... when its points come down to this height (a face, not a roof seen over something)
  // An object narrower, seen from the sensor, than this azimuth span is one LiDAR column: at grazing
  // incidence consecutive columns land metres apart along a face (0.2 deg at 60 m on a face 2.4 m to
  // the side: 5.4 m), and a lone column's place on the face is fixed by the sensor, so it slides along
  // a parked truck at the observer's own speed and is tracked as a mover. No vehicle in range is
  // narrower than two columns (1.9 m at 100 m is 1.1 deg). The run sets half its LiDAR's azimuth step;
  // 0 keeps every object.
  double min_azimuth_span_deg = 0.1;
  bool drivable_only = true;         // keep only cells over drivable space
  int bytes_per_point = kBytesPerPoint;
  bool operator==(const ExtractionConfig&) const = default;
};

// Checks the config (positive cell and extent, clearance < max height, min_points >= 1).
Status validate(const ExtractionConfig& config);

class ObjectExtractor {
 public:
  // map must outlive the extractor; null map = flat ground at z 0, everything drivable.
  ObjectExtractor(const DrivableMap* map, ExtractionConfig config);
  // Objects of one frame, ordered by their first cell (row-major) so ids are deterministic.
  std::vector<DetectedObject> extract(const PointCloud& cloud, OccupancyGrid* grid = nullptr) const;
  const ExtractionConfig& config() const { return config_; }

 private:
  const DrivableMap* map_;
  ExtractionConfig config_;
};

// The oriented rectangle around the points' (x, y) whose orientation best puts them on its edges (the
// closeness criterion of L-shape fitting, Zhang et al. 2017; OpenCV's minimum-area rectangle is one
// candidate, but on an L-shaped view it ties with the rectangle along the L's hypotenuse); length >=
// width and heading along the length. Degenerate input gives a box of size zero at the mean.
OrientedBox2 fit_box(std::span<const Eigen::Vector3f> points);
// Whether the points, seen from sensor_xy, span at least min_span_rad of azimuth (0: always).
bool spans_azimuth(std::span<const Eigen::Vector3f> points, const Eigen::Vector2d& sensor_xy, double min_span_rad);
// `box` (fit to `points`) widened to min_width_m when it is thinner (a face seen alone), on the side
// away from the seen face: the edge the points crowd, or for a lone line the side facing `sensor_xy`.
OrientedBox2 complete_box(OrientedBox2 box, std::span<const Eigen::Vector3f> points, const Eigen::Vector2d& sensor_xy,
                          double min_width_m);
// `box` grown to min_length_m along whichever of its axes is nearer the line of sight from sensor_xy,
// away from the sensor (the unseen length of a heavy vehicle), when that extent is shorter and the box
// is no longer than max_face_m (an end face, perhaps with a bit of side: a longer box shows a side,
// whose unseen depth is only the vehicle's width); length >= width afterwards.
OrientedBox2 extend_away_from_sensor(OrientedBox2 box, const Eigen::Vector2d& sensor_xy, double min_length_m,
                                     double max_face_m = 3.0);

}  // namespace autocast::perception
