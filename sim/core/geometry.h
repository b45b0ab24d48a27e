// Pose and box value types on Eigen. Headings are radians, counter-clockwise from +x (east), as in
// a right-handed map frame; the SUMO bridge converts SUMO's compass degrees.
#pragma once

#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace autocast {

inline constexpr double kPi = std::numbers::pi;

// Wraps an angle to (-pi, pi].
double wrap_angle(double a);
// Headings a and b (radians) cross: at least min_deg apart and at least min_deg from opposite (two
// cars passing each other in their own lanes do not cross).
bool headings_across(double a, double b, double min_deg);

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;  // CCW from +x

  Eigen::Vector2d position() const { return {x_m, y_m}; }
  Eigen::Vector2d forward() const { return {std::cos(heading_rad), std::sin(heading_rad)}; }
  // Map-frame point of a point given in this pose's body frame (x forward, y left).
  Eigen::Vector2d to_world(const Eigen::Vector2d& body) const;
  Eigen::Vector2d to_body(const Eigen::Vector2d& world) const;
  bool operator==(const Pose2&) const = default;
};

// Full 6-DoF pose for sensors; vehicles are flat (roll = pitch = 0) but elevation is kept.
Eigen::Isometry3d make_pose3(double x_m, double y_m, double z_m, double heading_rad);

// An oriented rectangle in the map plane.
struct OrientedBox2 {
  Eigen::Vector2d center{0.0, 0.0};
  double length_m = 0.0;  // along heading
  double width_m = 0.0;   // across heading
  double heading_rad = 0.0;

  std::array<Eigen::Vector2d, 4> corners() const;  // CCW, starting front-left
  bool contains(const Eigen::Vector2d& p) const;
  bool operator==(const OrientedBox2&) const = default;
};

// Separating-axis test; touching counts as intersecting.
bool boxes_intersect(const OrientedBox2& a, const OrientedBox2& b);
// Smallest distance between the two rectangles (0 when they overlap).
double box_distance(const OrientedBox2& a, const OrientedBox2& b);
// box_distance(a, b) <= gap and < gap, the costly distance skipped where the centres, less both
// circumradii, are already farther apart than gap (most pairs of a busy scene).
bool boxes_within(const OrientedBox2& a, const OrientedBox2& b, double gap);
bool boxes_nearer_than(const OrientedBox2& a, const OrientedBox2& b, double gap);
// Distance from point p to segment [a, b].
double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b);

}  // namespace autocast
