#include "perception/objects.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

namespace autocast::perception {

Expected<DrivableMap> DrivableMap::build(const RoadNetwork& net, double cell_m, double margin_m) {
  if (!(cell_m > 0) || !std::isfinite(cell_m)) return Error{"drivable map: cell_m=" + std::to_string(cell_m) + "; expected > 0"};
  if (!(margin_m >= 0)) return Error{"drivable map: margin_m=" + std::to_string(margin_m) + "; expected >= 0"};
  DrivableMap m;
  m.cell_m_ = cell_m;
  Eigen::Vector2d lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()), hi = -lo;
  double zmin = std::numeric_limits<double>::infinity();
  for (const auto& lane : net.lanes) {
    if (lane.shape.size() < 2)
      return Error{"road network: lane '" + lane.id + "' has fewer than 2 shape points"};
    for (const auto& p : lane.shape) {
      lo = lo.cwiseMin(p.head<2>() - Eigen::Vector2d::Constant(lane.width_m));
      hi = hi.cwiseMax(p.head<2>() + Eigen::Vector2d::Constant(lane.width_m));
      zmin = std::min(zmin, p.z());
    }
  }
  for (const auto& j : net.junctions)
    for (const auto& p : j.outline) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  if (!std::isfinite(lo.x())) { lo = {0, 0}; hi = {1, 1}; zmin = 0; }
  if (!std::isfinite(zmin)) zmin = 0;
  m.base_z_ = zmin;
  m.origin_ = lo.array() - 2.0;
  m.w_ = static_cast<int>(std::ceil((hi.x() - lo.x() + 4.0) / cell_m));
  m.h_ = static_cast<int>(std::ceil((hi.y() - lo.y() + 4.0) / cell_m));
  if (static_cast<double>(m.w_) * m.h_ > 4e8)
    return Error{"drivable map: network of " + std::to_string(hi.x() - lo.x()) + " x " + std::to_string(hi.y() - lo.y()) +
                 " m at cell_m=" + std::to_string(cell_m) + " needs more than 4e8 cells; use a larger cell"};
  cv::Mat mask(m.h_, m.w_, CV_8U, cv::Scalar(0));
  cv::Mat z(m.h_, m.w_, CV_32F, cv::Scalar(static_cast<float>(zmin)));
  // Sub-pixel rasterisation with 4 fractional bits for accuracy at fine cells.
  constexpr int kShift = 4;
  auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() - m.origin_.x()) / cell_m * (1 << kShift))),
                     static_cast<int>(std::lround((p.y() - m.origin_.y()) / cell_m * (1 << kShift))));
  };
  for (const auto& j : net.junctions) {
    if (j.outline.size() < 3) continue;
    std::vector<cv::Point> poly;
    for (const auto& p : j.outline) poly.push_back(px(p));
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255), cv::LINE_8, kShift);
  }
  for (const auto& lane : net.lanes) {
    const double half = lane.width_m / 2 + margin_m;
    for (std::size_t i = 0; i + 1 < lane.shape.size(); ++i) {
      const Eigen::Vector2d p = lane.shape[i].head<2>(), q = lane.shape[i + 1].head<2>();
      Eigen::Vector2d d = q - p;
      if (d.norm() < 1e-9) continue;
      d.normalize();
      const Eigen::Vector2d n(-d.y() * half, d.x() * half);
      const cv::Point quad[4] = {px(p + n), px(p - n), px(q - n), px(q + n)};
      const float zs = static_cast<float>((lane.shape[i].z() + lane.shape[i + 1].z()) / 2);
      cv::fillConvexPoly(mask, quad, 4, cv::Scalar(255), cv::LINE_8, kShift);
      cv::fillConvexPoly(z, quad, 4, cv::Scalar(zs), cv::LINE_8, kShift);
      // Round joints so bends leave no notches.
      cv::circle(mask, px(q), static_cast<int>(half / cell_m * (1 << kShift)), cv::Scalar(255), cv::FILLED, cv::LINE_8, kShift);
    }
  }
  m.mask_.assign(mask.datastart, mask.dataend);
  m.z_.assign(reinterpret_cast<const float*>(z.datastart), reinterpret_cast<const float*>(z.dataend));
  return m;
}

bool DrivableMap::drivable(double x, double y) const {
  const int c = static_cast<int>(std::floor((x - origin_.x()) / cell_m_)), r = static_cast<int>(std::floor((y - origin_.y()) / cell_m_));
  if (c < 0 || r < 0 || c >= w_ || r >= h_) return false;
  return mask_[static_cast<std::size_t>(r) * w_ + c] != 0;
}

double DrivableMap::ground_z(double x, double y) const {
  const int c = static_cast<int>(std::floor((x - origin_.x()) / cell_m_)), r = static_cast<int>(std::floor((y - origin_.y()) / cell_m_));
  if (c < 0 || r < 0 || c >= w_ || r >= h_) return base_z_;
  return z_[static_cast<std::size_t>(r) * w_ + c];
}

bool OccupancyGrid::index(const Eigen::Vector2d& p, int& col, int& row) const {
  col = static_cast<int>(std::floor((p.x() - origin.x()) / cell_m));
  row = static_cast<int>(std::floor((p.y() - origin.y()) / cell_m));
  return col >= 0 && row >= 0 && col < size && row < size;
}

void OccupancyGrid::mark_objects(std::span<const Eigen::Vector3f> points_world) {
  for (const auto& p : points_world) {
    int c, r;
    if (index(p.head<2>().cast<double>(), c, r)) cells[static_cast<std::size_t>(r) * size + c] = CellState::kObject;
  }
}

Status validate(const ExtractionConfig& c) {
  if (!(c.cell_m > 0) || !std::isfinite(c.cell_m)) return Error{"perception.cell_m: " + std::to_string(c.cell_m) + "; expected > 0"};
  if (!(c.half_extent_m > c.cell_m)) return Error{"perception.half_extent_m: " + std::to_string(c.half_extent_m) + "; expected > cell_m"};
  if (c.half_extent_m / c.cell_m > 8192) return Error{"perception.half_extent_m / cell_m > 8192 cells; expected a smaller grid"};
  if (!(c.ground_clearance_m < c.max_height_m)) return Error{"perception.ground_clearance_m must be below max_height_m"};
  if (c.merge_gap_cells < 0 || c.merge_gap_cells > 8)
    return Error{"perception.merge_gap_cells: " + std::to_string(c.merge_gap_cells) + "; expected 0..8"};
  if (c.fragment_points < 0 || !(c.fragment_gap_m >= 0))
    return Error{"perception.fragment_points / fragment_gap_m: expected >= 0"};
  if (c.min_points < 1) return Error{"perception.min_points: " + std::to_string(c.min_points) + "; expected >= 1"};
  if (c.bytes_per_point < 1) return Error{"perception.bytes_per_point: " + std::to_string(c.bytes_per_point) + "; expected >= 1"};
  return ok_status();
}

ObjectExtractor::ObjectExtractor(const DrivableMap* map, ExtractionConfig config) : map_(map), config_(config) {
  AC_CHECK(validate(config_).ok());
}

OrientedBox2 fit_box(std::span<const Eigen::Vector3f> points) {
  OrientedBox2 box;
  if (points.empty()) return box;
  std::vector<cv::Point2f> xy;
  xy.reserve(points.size());
  Eigen::Vector2d mean(0, 0);
  for (const auto& p : points) {
    xy.emplace_back(p.x(), p.y());
    mean += p.head<2>().cast<double>();
  }
  mean /= static_cast<double>(points.size());
  if (points.size() < 3) { box.center = mean; return box; }
  const cv::RotatedRect rr = cv::minAreaRect(xy);
  box.center = {rr.center.x, rr.center.y};
  double a = rr.angle * kPi / 180.0;  // angle of the "width" side in OpenCV's convention
  double len = rr.size.width, wid = rr.size.height;
  if (len < wid) { std::swap(len, wid); a += kPi / 2; }
  box.length_m = len;
  box.width_m = wid;
  box.heading_rad = wrap_angle(a);
  // A box has no front: keep headings in (-pi/2, pi/2] so equal boxes compare equal.
  if (box.heading_rad > kPi / 2) box.heading_rad -= kPi;
  if (box.heading_rad <= -kPi / 2) box.heading_rad += kPi;
  return box;
}

std::vector<DetectedObject> ObjectExtractor::extract(const PointCloud& cloud, OccupancyGrid* grid_out) const {
  const ExtractionConfig& c = config_;
  OccupancyGrid local;
  OccupancyGrid& g = grid_out ? *grid_out : local;
  g.cell_m = c.cell_m;
  g.size = static_cast<int>(std::ceil(2 * c.half_extent_m / c.cell_m));
  const Eigen::Vector2d s = cloud.sensor_pose.translation().head<2>();
  // Snap the window to whole cells of the map frame so the grid does not shimmer as the sensor moves.
  g.origin = ((s.array() - c.half_extent_m) / c.cell_m).floor() * c.cell_m;
  const std::size_t ncell = static_cast<std::size_t>(g.size) * g.size;
  g.cells.assign(ncell, CellState::kUnknown);
  // The per-cell drivable layer is only for callers that want the grid (rendering, fusion, planning);
  // extraction itself looks up drivable space per above-ground point, which is far cheaper.
  if (grid_out) {
    g.drivable.assign(ncell, 1);
    if (map_)
      for (int r = 0; r < g.size; ++r)
        for (int col = 0; col < g.size; ++col)
          g.drivable[static_cast<std::size_t>(r) * g.size + col] =
              map_->drivable(g.origin.x() + (col + 0.5) * c.cell_m, g.origin.y() + (r + 0.5) * c.cell_m) ? 1 : 0;
  } else {
    g.drivable.clear();
  }

  cv::Mat occ(g.size, g.size, CV_8U, cv::Scalar(0));
  std::vector<std::int32_t> point_cell(cloud.points_world.size(), -1);
  const double inv_cell = 1.0 / c.cell_m;
  for (std::size_t i = 0; i < cloud.points_world.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points_world[i];
    const int col = static_cast<int>(std::floor((p.x() - g.origin.x()) * inv_cell));
    const int row = static_cast<int>(std::floor((p.y() - g.origin.y()) * inv_cell));
    if (col < 0 || row < 0 || col >= g.size || row >= g.size) continue;
    const std::size_t k = static_cast<std::size_t>(row) * g.size + col;
    const double h = p.z() - (map_ ? map_->ground_z(p.x(), p.y()) : 0.0);
    if (h < c.ground_clearance_m) {
      if (g.cells[k] == CellState::kUnknown) g.cells[k] = CellState::kGround;
      continue;
    }
    if (h > c.max_height_m) continue;
    if (c.drivable_only && map_ && !map_->drivable(p.x(), p.y())) continue;
    g.cells[k] = CellState::kObject;
    occ.at<std::uint8_t>(row, col) = 255;
    point_cell[i] = static_cast<std::int32_t>(k);
  }

  cv::Mat labels;
  if (c.merge_gap_cells > 0) {
    const int k = 2 * c.merge_gap_cells + 1;
    cv::morphologyEx(occ, occ, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  }
  const int n = cv::connectedComponents(occ, labels, 8, CV_32S);
  // Label order from OpenCV is raster order of first pixel: deterministic ids.
  std::vector<std::vector<std::size_t>> members(static_cast<std::size_t>(std::max(0, n)));
  for (std::size_t i = 0; i < point_cell.size(); ++i) {
    if (point_cell[i] < 0) continue;
    const int l = labels.at<std::int32_t>(point_cell[i] / g.size, point_cell[i] % g.size);
    if (l > 0) members[l].push_back(i);
  }
  // Fragments (few points) join the nearest larger component within fragment_gap_m.
  std::vector<OrientedBox2> boxes(members.size());
  for (int l = 1; l < n; ++l) {
    std::vector<Eigen::Vector3f> pts;
    for (std::size_t i : members[l]) pts.push_back(cloud.points_world[i]);
    boxes[l] = fit_box(pts);
  }
  for (int l = 1; l < n; ++l) {
    if (members[l].empty() || static_cast<int>(members[l].size()) > c.fragment_points) continue;
    int best = -1;
    double best_d = c.fragment_gap_m;
    for (int m = 1; m < n; ++m) {
      if (m == l || members[m].size() <= members[l].size()) continue;
      const double d = box_distance(boxes[l], boxes[m]);
      if (d <= best_d) { best_d = d; best = m; }
    }
    if (best < 0) continue;
    members[best].insert(members[best].end(), members[l].begin(), members[l].end());
    members[l].clear();
  }
  std::vector<DetectedObject> out;
  for (int l = 1; l < n; ++l) {
    auto& idx = members[l];
    std::sort(idx.begin(), idx.end());
    if (static_cast<int>(idx.size()) < c.min_points) continue;
    DetectedObject o;
    o.id = ObjectId{static_cast<std::int32_t>(out.size())};
    o.points_world.reserve(idx.size());
    o.z_min_m = std::numeric_limits<double>::infinity();
    o.z_max_m = -o.z_min_m;
    std::map<std::int32_t, int> votes;
    for (std::size_t i : idx) {
      const auto& p = cloud.points_world[i];
      o.points_world.push_back(p);
      o.z_min_m = std::min<double>(o.z_min_m, p.z());
      o.z_max_m = std::max<double>(o.z_max_m, p.z());
      if (i < cloud.tags.size() && cloud.tags[i].kind == HitKind::kVehicle) votes[cloud.tags[i].vehicle.value]++;
    }
    int best = 0;
    for (const auto& [v, k] : votes)
      if (k > best) { best = k; o.truth_vehicle = VehicleId{v}; }
    o.box = fit_box(o.points_world);
    o.payload_bytes = static_cast<std::int64_t>(o.points_world.size()) * c.bytes_per_point;
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace autocast::perception
