// The planner of one vehicle (§4.3.2): drivable grid with its objects -> A* path toward the route
// goal -> speed profile -> conflict prediction against moving objects and received trajectories ->
// the trajectory to follow and broadcast (stopping before a predicted conflict). Pure: plain values
// in, plain values out; the only state is the reusable grid and the progress along the route.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "perception/types.h"
#include "planner/conflict.h"
#include "planner/grid.h"
#include "planner/path_search.h"
#include "planner/reference_path.h"
#include "planner/speed_profile.h"
#include "sim/core/ids.h"
#include "sim/core/road_network.h"
#include "sim/core/status.h"
#include "sim/core/time.h"
#include "sim/core/trajectory.h"

namespace autocast::planner {

struct PlannerParams {
  double cell_m = 0.5;                 // grid cell (AutoCast's A* uses 0.5 m)
  double grid_margin_m = 20.0;         // grid = route bounding box grown by this
  // A route whose grid would be larger than a window round the ego gets a moving window instead
  // (Planner::create): the route from grid_margin_m behind the ego to twice the planning distance
  // (plus the search's step and grid_margin_m) ahead, grown by the larger of grid_margin_m and
  // sensor_range_m, rebuilt when what the ego needs leaves it.
  double sensor_range_m = 0.0;         // the ego's LiDAR range (lidar.range_m)
  std::int64_t max_grid_cells = 4'000'000;
  ObstacleParams obstacles;
  SearchParams search;
  SpeedParams speed;
  ConflictParams conflict;
  double stop_margin_m = 2.0;          // stop this far (centre, along the path) before the first conflicting waypoint
  // ... and, yielding to a path that crosses its own (headings more than crossing_angle_deg apart),
  // far enough back that the whole body keeps this distance from it (the run: near_miss_m). Measured
  // along its own path only, the stop of a car waiting inside a turn left its front corner ~1 m from
  // the passing car. 0 = off.
  double yield_clearance_m = 0.0;
  double crossing_angle_deg = 30.0;
  double plan_min_m = 30.0;            // planning distance: max(plan_min_m, plan_time_s * speed)
  // A route's lane change (ReferencePath::lane_changes) moves the reference across over this time at
  // the target speed (at least search.min_speed_for_curvature_mps) (planner.lane_change_s).
  double lane_change_s = 4.0;
  // Giving way to the target lane's traffic, it drives this much slower than the car it gives way to
  // (planner.lane_change_drift_mps).
  double lane_change_drift_mps = 3.0;
  double plan_time_s = 6.0;
  double self_filter_margin_m = 1.0;   // objects whose centre is inside the own box grown by this are the ego itself
  bool ignore_following = true;        // ignore same-direction objects behind the ego in conflict prediction
                                       // (except, while a lane change of the route is within the plan's reach,
                                       // those not in the ego's lane: the target lane's traffic)
  // Others predicted along the lane they drive in (the along-lane part of their velocity) rather than
  // straight on: a lane-keeping car (the reference's stream, CARLA's lane-following agents) brakes
  // for a car that enters its lane, not for one drifting toward the lane line in its own.
  bool predict_along_lanes = false;
  double conflict_hold_s = 1.5;        // a conflict no longer predicted is kept this long at its place on the route (planner.conflict_hold_s)
  double road_overhang_m = 0.45;       // the body may overhang the road's edge this far (planner.road_overhang_m)
  // With no way on at full clearance, a car at walking pace may creep on with clearance_m dropped to
  // crawl_clearance_m, at crawl_speed_mps at most (the clearance covers tracking error at speed).
  double crawl_speed_mps = 1.5;        // (planner.crawl_speed_mps; 0 = never)
  double crawl_clearance_m = 0.0;
  bool operator==(const PlannerParams&) const = default;
};

struct EgoState {
  VehicleId id;
  Pose2 pose;            // centre of the body
  double speed_mps = 0.0;
  double length_m = 4.5;
  double width_m = 1.8;
  bool operator==(const EgoState&) const = default;
};

// Another vehicle's trajectory from its control message.
struct ReceivedTrajectory {
  VehicleId sender;
  Trajectory trajectory;
  double length_m = 4.5;
  double width_m = 1.8;
  bool operator==(const ReceivedTrajectory&) const = default;
};

struct Plan {
  Time time;
  PathResult path;
  Trajectory nominal;                 // the path at the speed profile without any conflict stop
  Trajectory trajectory;              // what to follow and broadcast
  std::optional<Conflict> conflict;   // first predicted conflict on the nominal trajectory
  std::optional<double> stop_s_m;     // planned stop (along the path), when stopping
  double route_s_m = 0.0;             // ego progress along the route
  double goal_s_m = 0.0;
  int blocked_cells = 0;
  bool grid_moved = false;            // the moving grid window was rebuilt round the ego this tick
  bool crawl = false;                 // creeping on at crawl clearance and speed (PlannerParams::crawl_speed_mps)
  // Giving way during a lane change of the route: the plan stays in the old lane (ReferencePath::keeping_lane).
  bool kept_lane = false;
  std::vector<PredictedObject> predicted;  // the moving objects considered
  bool operator==(const Plan&) const = default;
};

// The trajectory continued past its last waypoint along `route` at its final speed, keeping its
// lateral offset, until `until` or the route's end. A planner plans plan_time_s ahead; what it
// announces as its intent is extrapolated further so that relevance (§4.3.1: "by extrapolating these
// trajectories ...") can see a conflict as far ahead as its horizon. Unchanged when it ends at rest.
Trajectory continue_along_route(const Trajectory& t, const ReferencePath& route, Time until, double step_m);

// The length of the route's lane changes for these parameters (lane_change_s at the target speed).
double lane_change_length_m(const PlannerParams& params);

class Planner {
 public:
  // Grid over the route's bounding box (+ grid_margin_m) rasterised from the network, or, when that
  // is larger than a window round the ego (PlannerParams::sensor_range_m), a window that moves with it.
  static Expected<Planner> create(const RoadNetwork& net, ReferencePath route, const PlannerParams& params);
  // A fixed grid.
  Planner(DrivableGrid road, ReferencePath route, const PlannerParams& params);

  // One planning tick. tracks: own and received objects (Track::shared); received: other vehicles'
  // trajectories (the own id is skipped).
  Plan plan(Time now, const EgoState& ego, const std::vector<perception::Track>& tracks,
            const std::vector<ReceivedTrajectory>& received);

  const ReferencePath& route() const { return route_; }
  const DrivableGrid& grid() const { return grid_; }
  const PlannerParams& params() const { return params_; }
  bool moving_grid() const { return road_ != nullptr; }
  int grid_rebuilds() const { return rebuilds_; }
  // The speed to drive at from the next plan on (an arrival-synchronised actor, planner/arrival_sync.h).
  void set_target_speed(double mps) { params_.speed.target_speed_mps = mps; }

 private:
  // Rebuilds the moving window when the route ahead or the sensor's reach round the ego leaves it.
  bool follow_ego(const EgoState& ego);

  PlannerParams params_;
  ReferencePath route_;
  DrivableGrid grid_;
  RouteField field_;
  std::optional<double> last_s_;
  PathResult last_path_;  // the path of the previous tick (continue_path)
  struct HeldConflict {
    Conflict conflict;
    double route_s_m = 0.0;  // its onset along the route
    double stop_route_s_m = 0.0;  // its stop along the route
    Time until;
    bool operator==(const HeldConflict&) const = default;
  };
  std::optional<HeldConflict> held_;
  // The route keeping its old lane at a lane change, and its field on the current grid (built when
  // first needed: for the change keep_change_, at grid build keep_grid_).
  ReferencePath keep_route_;
  RouteField keep_field_;
  std::ptrdiff_t keep_change_ = -1;
  int keep_grid_ = -1;
  std::shared_ptr<const RoadRaster> road_;  // the network to rebuild the window from (moving grid only)
  Eigen::Vector2d lattice_{0, 0};           // the full route grid's origin
  int rebuilds_ = 0;
};

}  // namespace autocast::planner
