#include "perception/objects.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "perception/spatial.h"
#include "sim/core/check.h"

namespace autocast::perception {

Expected<DrivableMap> DrivableMap::build(const RoadNetwork& net, double cell_m, double margin_m) {
  if (!(cell_m > 0) || !std::isfinite(cell_m)) return Error{"drivable map: cell_m=" + std::to_string(cell_m) + "; expected > 0"};
  if (!(margin_m >= 0)) return Error{"drivable map: margin_m=" + std::to_string(margin_m) + "; expected >= 0"};
  DrivableMap m;
  m.cell_m_ = cell_m;
  m.inv_cell_ = 1.0 / cell_m;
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
  m.flat_ = std::all_of(m.z_.begin(), m.z_.end(), [&](float v) { return static_cast<double>(v) == m.base_z_; });
  return m;
}

namespace {

// floor(v) as an int for |v| < 2^31: a truncating cast corrected for negatives (std::floor is a libm
// call on baseline x86-64, and extraction takes three per LiDAR point).
int floor_int(double v) {
  const int i = static_cast<int>(v);
  return i - (v < i);
}

}  // namespace

std::ptrdiff_t DrivableMap::cell(double x, double y) const {
  const int c = floor_int((x - origin_.x()) * inv_cell_), r = floor_int((y - origin_.y()) * inv_cell_);
  if (c < 0 || r < 0 || c >= w_ || r >= h_) return -1;
  return static_cast<std::ptrdiff_t>(r) * w_ + c;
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
  if (c.fragment_points < 0 || !(c.fragment_gap_m >= 0) || !(c.along_gap_m >= 0))
    return Error{"perception.fragment_points / fragment_gap_m / along_gap_m: expected >= 0"};
  if (!(c.min_width_m >= 0)) return Error{"perception.min_width_m: " + std::to_string(c.min_width_m) + "; expected >= 0"};
  if (!(c.min_azimuth_span_deg >= 0 && c.min_azimuth_span_deg < 180))
    return Error{"perception.min_azimuth_span_deg: " + std::to_string(c.min_azimuth_span_deg) + "; expected in [0, 180)"};
  if (c.min_points < 1) return Error{"perception.min_points: " + std::to_string(c.min_points) + "; expected >= 1"};
  if (c.bytes_per_point < 1) return Error{"perception.bytes_per_point: " + std::to_string(c.bytes_per_point) + "; expected >= 1"};
  return ok_status();
}

ObjectExtractor::ObjectExtractor(const DrivableMap* map, ExtractionConfig config) : map_(map), config_(config) {
  AC_CHECK(validate(config_).ok());
}

namespace {

// Closeness criterion of L-shape fitting (Zhang, Xu, Dolan, "Efficient L-shape fitting for vehicle
// detection using laser scanners", IEEE IV 2017, Alg. 4): with the points projected on the axes at
// angle theta, each point's distance to the nearer of the two nearest box edges, d, scores
// 1 / max(d, d0). The best theta puts the points on two edges, as a LiDAR sees a vehicle.
// (ux, uy) = (cos theta, sin theta).
double closeness(std::span<const Eigen::Vector2d> xy, double ux, double uy) {
  constexpr double kD0 = 0.01;  // the paper's d0, metres
  constexpr std::size_t kMax = 64;  // fit_box passes at most this many points
  alignas(16) double c1[kMax], c2[kMax], term[kMax];  // each point's projections and score, kept for the next pass
  AC_CHECK_LE(xy.size(), kMax);
  const std::size_t n = xy.size();
  double lo1 = std::numeric_limits<double>::infinity(), hi1 = -lo1, lo2 = lo1, hi2 = hi1;
  std::size_t i = 0;
#if defined(__SSE2__)
  // Two points at a time. Every lane does the scalar loop's very operations (products, sums,
  // comparisons, the division), so each projection and term is the same number; the extremes do not
  // depend on the order they are taken in, and the score is summed in point order below.
  {
    const __m128d vux = _mm_set1_pd(ux), vuy = _mm_set1_pd(uy), vnuy = _mm_set1_pd(-uy);
    __m128d vlo1 = _mm_set1_pd(lo1), vhi1 = _mm_set1_pd(hi1), vlo2 = vlo1, vhi2 = vhi1;
    const double* p = xy.data()->data();  // x0 y0 x1 y1 ...
    for (; i + 2 <= n; i += 2) {
      const __m128d a = _mm_loadu_pd(p + 2 * i), b = _mm_loadu_pd(p + 2 * i + 2);
      const __m128d x = _mm_unpacklo_pd(a, b), y = _mm_unpackhi_pd(a, b);
      const __m128d p1 = _mm_add_pd(_mm_mul_pd(x, vux), _mm_mul_pd(y, vuy));
      const __m128d p2 = _mm_add_pd(_mm_mul_pd(x, vnuy), _mm_mul_pd(y, vux));
      _mm_store_pd(c1 + i, p1);
      _mm_store_pd(c2 + i, p2);
      vlo1 = _mm_min_pd(p1, vlo1); vhi1 = _mm_max_pd(p1, vhi1);
      vlo2 = _mm_min_pd(p2, vlo2); vhi2 = _mm_max_pd(p2, vhi2);
    }
    alignas(16) double l1[2], h1[2], l2[2], h2[2];
    _mm_store_pd(l1, vlo1); _mm_store_pd(h1, vhi1); _mm_store_pd(l2, vlo2); _mm_store_pd(h2, vhi2);
    lo1 = std::min(l1[0], l1[1]); hi1 = std::max(h1[0], h1[1]);
    lo2 = std::min(l2[0], l2[1]); hi2 = std::max(h2[0], h2[1]);
  }
#endif
  for (; i < n; ++i) {
    c1[i] = xy[i].x() * ux + xy[i].y() * uy;
    c2[i] = xy[i].x() * -uy + xy[i].y() * ux;
    lo1 = std::min(lo1, c1[i]); hi1 = std::max(hi1, c1[i]);
    lo2 = std::min(lo2, c2[i]); hi2 = std::max(hi2, c2[i]);
  }
  i = 0;
#if defined(__SSE2__)
  {
    const __m128d vlo1 = _mm_set1_pd(lo1), vhi1 = _mm_set1_pd(hi1), vlo2 = _mm_set1_pd(lo2), vhi2 = _mm_set1_pd(hi2);
    const __m128d d0 = _mm_set1_pd(kD0), one = _mm_set1_pd(1.0);
    for (; i + 2 <= n; i += 2) {
      const __m128d p1 = _mm_load_pd(c1 + i), p2 = _mm_load_pd(c2 + i);
      // std::min(a, b) is b < a ? b : a, i.e. _mm_min_pd(b, a); std::max(d, d0) is _mm_max_pd(d0, d).
      const __m128d d1 = _mm_min_pd(_mm_sub_pd(p1, vlo1), _mm_sub_pd(vhi1, p1));
      const __m128d d2 = _mm_min_pd(_mm_sub_pd(p2, vlo2), _mm_sub_pd(vhi2, p2));
      _mm_store_pd(term + i, _mm_div_pd(one, _mm_max_pd(d0, _mm_min_pd(d2, d1))));
    }
  }
#endif
  for (; i < n; ++i) {
    const double d1 = std::min(hi1 - c1[i], c1[i] - lo1), d2 = std::min(hi2 - c2[i], c2[i] - lo2);
    term[i] = 1.0 / std::max(std::min(d1, d2), kD0);
  }
  double score = 0;
  for (std::size_t k = 0; k < n; ++k) score += term[k];
  return score;
}

// fit_box's search angles: 45 coarse ones, k x 2 degrees, and about each the 21 fine ones, coarse
// + f x 0.2 degrees (f = -10..10), as (cos, sin) made once, from the very expressions fit_box used
// to evaluate, so every box is what it was when each angle paid its own sincos.
struct SearchAngles {
  static constexpr int kCoarse = 45, kFine = 10;
  static constexpr double kStep = 2 * kPi / 180;
  std::array<Eigen::Vector2d, kCoarse> coarse;
  std::array<std::array<Eigen::Vector2d, 2 * kFine + 1>, kCoarse> fine;
  static Eigen::Vector2d unit(double theta) { return {std::cos(theta), std::sin(theta)}; }
  static double fine_angle(double coarse_theta, int f) { return coarse_theta + f * kStep / 10; }
  SearchAngles() {
    for (int k = 0; k < kCoarse; ++k) {
      coarse[static_cast<std::size_t>(k)] = unit(k * kStep);
      for (int f = -kFine; f <= kFine; ++f) fine[static_cast<std::size_t>(k)][static_cast<std::size_t>(f + kFine)] = unit(fine_angle(k * kStep, f));
    }
  }
};

}  // namespace

OrientedBox2 fit_box(std::span<const Eigen::Vector3f> points) {
  OrientedBox2 box;
  if (points.empty()) return box;
  Eigen::Vector2d mean(0, 0);
  for (const auto& p : points) mean += p.head<2>().cast<double>();
  mean /= static_cast<double>(points.size());
  if (points.size() < 3) { box.center = mean; return box; }
  // Orientation: the closeness search over at most 64 evenly strided points (relative to the mean, for
  // precision), 2 degree steps over [0, 90) plus OpenCV's minimum-area angle, refined in 0.2 degree steps.
  // minAreaRect alone is ambiguous on an L: the rectangle along the L's hypotenuse has the same area.
  constexpr std::size_t kMaxSearchPoints = 64;  // closeness() keeps its projections for as many
  const std::size_t stride = (points.size() + kMaxSearchPoints - 1) / kMaxSearchPoints;
  std::vector<Eigen::Vector2d> xy;
  std::vector<cv::Point2f> cv_xy;
  for (std::size_t i = 0; i < points.size(); i += stride) {
    xy.push_back(points[i].head<2>().cast<double>() - mean);
    cv_xy.emplace_back(static_cast<float>(xy.back().x()), static_cast<float>(xy.back().y()));
  }
  static const SearchAngles angles;
  double best_theta = cv::minAreaRect(cv_xy).angle * kPi / 180.0;
  Eigen::Vector2d best_u = SearchAngles::unit(best_theta);
  int best_coarse = -1;  // the coarse angle's index, -1 for minAreaRect's
  double best = closeness(xy, best_u.x(), best_u.y());
  for (int k = 0; k < SearchAngles::kCoarse; ++k) {
    const Eigen::Vector2d& u = angles.coarse[static_cast<std::size_t>(k)];
    if (const double c = closeness(xy, u.x(), u.y()); c > best) best = c, best_theta = k * SearchAngles::kStep, best_u = u, best_coarse = k;
  }
  const double coarse = best_theta;
  for (int f = -SearchAngles::kFine; f <= SearchAngles::kFine; ++f) {
    const Eigen::Vector2d u = best_coarse >= 0
                                  ? angles.fine[static_cast<std::size_t>(best_coarse)][static_cast<std::size_t>(f + SearchAngles::kFine)]
                                  : SearchAngles::unit(SearchAngles::fine_angle(coarse, f));
    if (const double c = closeness(xy, u.x(), u.y()); c > best) best = c, best_theta = SearchAngles::fine_angle(coarse, f), best_u = u;
  }
  // Extents from every point along the chosen axes.
  const Eigen::Vector2d e1 = best_u, e2(-e1.y(), e1.x());
  double lo1 = std::numeric_limits<double>::infinity(), hi1 = -lo1, lo2 = lo1, hi2 = hi1;
  for (const auto& p : points) {
    const Eigen::Vector2d q = p.head<2>().cast<double>() - mean;
    lo1 = std::min(lo1, q.dot(e1)); hi1 = std::max(hi1, q.dot(e1));
    lo2 = std::min(lo2, q.dot(e2)); hi2 = std::max(hi2, q.dot(e2));
  }
  box.center = mean + e1 * (lo1 + hi1) / 2 + e2 * (lo2 + hi2) / 2;
  double len = hi1 - lo1, wid = hi2 - lo2, a = best_theta;
  if (len < wid) { std::swap(len, wid); a += kPi / 2; }
  box.length_m = len;
  box.width_m = wid;
  box.heading_rad = wrap_angle(a);
  // A box has no front: keep headings in (-pi/2, pi/2] so equal boxes compare equal.
  if (box.heading_rad > kPi / 2) box.heading_rad -= kPi;
  if (box.heading_rad <= -kPi / 2) box.heading_rad += kPi;
  return box;
}

bool spans_azimuth(std::span<const Eigen::Vector3f> points, const Eigen::Vector2d& sensor_xy, double min_span_rad) {
  if (min_span_rad <= 0) return true;
  if (points.empty()) return false;
  // Bearings relative to the first point's: an object never wraps around its sensor.
  const Eigen::Vector2d d0 = points.front().head<2>().cast<double>() - sensor_xy;
  double lo = 0, hi = 0;
  for (const auto& p : points) {
    const Eigen::Vector2d d = p.head<2>().cast<double>() - sensor_xy;
    const double a = std::atan2(d0.x() * d.y() - d0.y() * d.x(), d0.dot(d));
    lo = std::min(lo, a), hi = std::max(hi, a);
    if (hi - lo >= min_span_rad) return true;
  }
  return false;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

OrientedBox2 complete_box(OrientedBox2 box, std::span<const Eigen::Vector3f> points, const Eigen::Vector2d& sensor_xy,
                          double min_width_m) {
  if (box.width_m >= min_width_m) return box;
  const Eigen::Vector2d lat(-std::sin(box.heading_rad), std::cos(box.heading_rad));
  // The unseen body lies beyond the edge away from the seen face. Of an L (a side and part of an end)
  // the seen side runs the box's length along one long edge, while the end touches the other edge only
  // at its corner; only a lone line is placed by the sensor's side of it. That side is unreliable at
  // grazing incidence: 4 degrees of heading error at 40 m moved it by 2.8 m and widened a car's box
  // toward the observer's lane. (The points do not tell it either: an end seen head-on has the most.)
  const Eigen::Vector2d fwd(std::cos(box.heading_rad), std::sin(box.heading_rad));
  double lo[2] = {kInf, kInf}, hi[2] = {-kInf, -kInf};  // along-extent of the points on each half
  for (const auto& p : points) {
    const Eigen::Vector2d d = p.head<2>().cast<double>() - box.center;
    const int h = d.dot(lat) > 0 ? 1 : 0;
    lo[h] = std::min(lo[h], d.dot(fwd)), hi[h] = std::max(hi[h], d.dot(fwd));
  }
  const double span_left = std::max(0.0, hi[1] - lo[1]), span_right = std::max(0.0, hi[0] - lo[0]);
  const bool l_shape = box.width_m > 0.05 && std::abs(span_left - span_right) > 0.25 * box.length_m;
  const double side = l_shape ? (span_left > span_right ? -1.0 : 1.0) : (box.center - sensor_xy).dot(lat) >= 0 ? 1.0 : -1.0;
  box.center += lat * side * (min_width_m - box.width_m) / 2;
  box.width_m = min_width_m;
  return box;
}

OrientedBox2 extend_away_from_sensor(OrientedBox2 box, const Eigen::Vector2d& sensor_xy, double min_length_m,
                                     double max_face_m) {
  if (box.length_m > max_face_m) return box;
  const Eigen::Vector2d fwd(std::cos(box.heading_rad), std::sin(box.heading_rad)), lat(-fwd.y(), fwd.x());
  const Eigen::Vector2d sight = box.center - sensor_xy;
  const bool along_length = std::abs(sight.dot(fwd)) >= std::abs(sight.dot(lat));
  double& extent = along_length ? box.length_m : box.width_m;
  if (extent >= min_length_m) return box;
  const Eigen::Vector2d axis = along_length ? fwd : lat;
  box.center += axis * (sight.dot(axis) >= 0 ? 1.0 : -1.0) * (min_length_m - extent) / 2;
  extent = min_length_m;
  if (box.width_m > box.length_m) {
    std::swap(box.width_m, box.length_m);
    box.heading_rad = wrap_angle(box.heading_rad + kPi / 2);
  }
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
  // The cell states and the per-cell drivable layer are only for callers that want the grid
  // (rendering, fusion, planning): extraction needs only the object layer (occ below) and looks up
  // drivable space per above-ground point, which spares a random write per ground point.
  const bool want_cells = grid_out != nullptr;
  if (want_cells) {
    g.cells.assign(ncell, CellState::kUnknown);
    g.drivable.assign(ncell, 1);
    if (map_)
      for (int r = 0; r < g.size; ++r)
        for (int col = 0; col < g.size; ++col)
          g.drivable[static_cast<std::size_t>(r) * g.size + col] =
              map_->drivable(g.origin.x() + (col + 0.5) * c.cell_m, g.origin.y() + (r + 0.5) * c.cell_m) ? 1 : 0;
  } else {
    g.cells.clear();
    g.drivable.clear();
  }

  // One pass over the points keeps the above-ground ones that count (in cloud order, with their
  // cell); the occupancy image is then made for their window only. Most points are ground and on a
  // flat map need nothing but their height, so that test comes first.
  struct ObjectPoint {
    std::uint32_t index;
    std::int32_t col, row;
  };
  std::vector<ObjectPoint> kept;
  kept.reserve(cloud.points_world.size() / 8);
  const double inv_cell = 1.0 / c.cell_m;
  const bool flat_map = map_ && map_->flat();
  const double flat_z = !map_ ? 0.0 : map_->base_z();
  int col_lo = g.size, col_hi = -1, row_lo = g.size, row_hi = -1;  // object cells' bounding window
  // Locals, not members or the cloud's fields: the loop appends to `kept`, which the compiler could
  // not otherwise tell from them, and reloaded every one at every point.
  const Eigen::Vector3f* const cloud_points = cloud.points_world.data();
  const std::size_t cloud_size = cloud.points_world.size();
  const DrivableMap* const map = map_;
  const double clearance = c.ground_clearance_m, max_height = c.max_height_m;
  for (std::size_t i = 0; i < cloud_size; ++i) {
    const Eigen::Vector3f& p = cloud_points[i];
    const std::ptrdiff_t map_cell = map && !flat_map ? map->cell(p.x(), p.y()) : -1;
    const double h = p.z() - (!map || flat_map ? flat_z : map->ground_z_at(map_cell));
    if (h < clearance) {
      if (want_cells) {
        const int col = floor_int((p.x() - g.origin.x()) * inv_cell), row = floor_int((p.y() - g.origin.y()) * inv_cell);
        if (col >= 0 && row >= 0 && col < g.size && row < g.size) {
          CellState& cell = g.cells[static_cast<std::size_t>(row) * g.size + col];
          if (cell == CellState::kUnknown) cell = CellState::kGround;
        }
      }
      continue;
    }
    if (h > max_height) continue;
    const int col = floor_int((p.x() - g.origin.x()) * inv_cell);
    const int row = floor_int((p.y() - g.origin.y()) * inv_cell);
    if (col < 0 || row < 0 || col >= g.size || row >= g.size) continue;
    if (c.drivable_only && map && !map->drivable_at(flat_map ? map->cell(p.x(), p.y()) : map_cell)) continue;
    if (want_cells) g.cells[static_cast<std::size_t>(row) * g.size + col] = CellState::kObject;
    kept.push_back({static_cast<std::uint32_t>(i), col, row});
    col_lo = std::min(col_lo, col), col_hi = std::max(col_hi, col);
    row_lo = std::min(row_lo, row), row_hi = std::max(row_hi, row);
  }

  // Closing and labelling run on the window around the object cells only (a frame's objects cover a
  // few percent of the grid), an image of its own. Its margin of 2 x merge_gap_cells + 1 empty cells
  // keeps the result that of the whole grid: the closing's dilation reaches merge_gap_cells beyond an
  // object cell, and any cell whose erosion neighbourhood leaves the window is itself empty after the
  // dilation, whatever lies beyond; labels keep their order (below).
  cv::Mat labels;
  int n = 1;  // the background label only
  std::vector<std::vector<std::size_t>> members;
  if (col_hi >= 0) {
    const int pad = 2 * c.merge_gap_cells + 1;
    // The origin on even cells: OpenCV labels 2 x 2 blocks in raster order, so an odd origin would
    // shift the blocks and reorder labels of components that start in the same block row.
    const int c0 = std::max(0, col_lo - pad) & ~1, r0 = std::max(0, row_lo - pad) & ~1;
    const int w = std::min(g.size, col_hi + pad + 1) - c0, hgt = std::min(g.size, row_hi + pad + 1) - r0;
    cv::Mat roi(hgt, w, CV_8U, cv::Scalar(0));
    for (const ObjectPoint& q : kept) roi.at<std::uint8_t>(q.row - r0, q.col - c0) = 255;
    if (c.merge_gap_cells > 0) {
      const int k = 2 * c.merge_gap_cells + 1;
      cv::morphologyEx(roi, roi, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(k, k)));
    }
    n = cv::connectedComponents(roi, labels, 8, CV_32S);
    // Label order from OpenCV is raster order of first pixel: deterministic ids.
    members.resize(static_cast<std::size_t>(std::max(0, n)));
    for (const ObjectPoint& q : kept) {
      const int l = labels.at<std::int32_t>(q.row - r0, q.col - c0);
      if (l > 0) members[l].push_back(q.index);
    }
  }
  members.resize(static_cast<std::size_t>(std::max(1, n)));
  // Fragments of one vehicle join (ExtractionConfig: fragment_points / fragment_gap_m, along_gap_m).
  std::vector<OrientedBox2> raw(members.size()), boxes(members.size());
  std::vector<Eigen::Vector3f> pts;
  auto refit = [&](int l) {
    pts.clear();
    for (std::size_t i : members[l]) pts.push_back(cloud.points_world[i]);
    raw[l] = fit_box(pts);
    boxes[l] = complete_box(raw[l], pts, s, c.min_width_m);
  };
  for (int l = 1; l < n; ++l) refit(l);
  // One of a, b is elongated (length >= 2 x width) and the other lies beyond one of its ends, within
  // along_gap_m and overlapping the strip along its axis (its half width plus a cell either side).
  auto beyond_end = [&](const OrientedBox2& A, const OrientedBox2& B) {
    if (A.length_m < 2 * A.width_m) return false;
    const Eigen::Vector2d f(std::cos(A.heading_rad), std::sin(A.heading_rad)), l(-f.y(), f.x());
    double lat_lo = std::numeric_limits<double>::infinity(), lat_hi = -lat_lo, along = 0;
    for (const auto& corner : B.corners()) {
      const Eigen::Vector2d d = corner - A.center;
      lat_lo = std::min(lat_lo, d.dot(l));
      lat_hi = std::max(lat_hi, d.dot(l));
      along = std::max(along, std::abs(d.dot(f)));
    }
    const double strip = A.width_m / 2 + c.cell_m;
    return lat_hi >= -strip && lat_lo <= strip && along > A.length_m / 2;
  };
  auto in_line = [&](int a, int b) {
    return boxes_within(raw[a], raw[b], c.along_gap_m) && (beyond_end(raw[a], raw[b]) || beyond_end(raw[b], raw[a]));
  };
  for (bool joined = true; joined;) {  // until no pair joins; a joined component is refitted at once
    joined = false;
    for (int a = 1; a < n; ++a)
      for (int b = 1; b < n && !members[a].empty(); ++b) {
        if (a == b || members[b].empty() || members[b].size() > members[a].size()) continue;
        if (members[b].size() == members[a].size() && b < a) continue;  // equal sizes: the lower label keeps
        // A small piece near a, or seen through a gap of a (in a's 2-D shadow) near a's completed body.
        const bool fragment = static_cast<int>(members[b].size()) <= c.fragment_points &&
                              (boxes_within(raw[a], raw[b], c.fragment_gap_m) ||
                               (segment_hits_box(s, raw[b].center, raw[a]) && boxes_within(boxes[a], raw[b], c.fragment_gap_m)));
        if (!fragment && !in_line(a, b)) continue;
        // Both hold their points in cloud order; so does the union (the box a refit gives is final).
        const auto mid = members[a].insert(members[a].end(), members[b].begin(), members[b].end());
        std::inplace_merge(members[a].begin(), mid, members[a].end());
        members[b].clear();
        refit(a);
        joined = true;
      }
  }
  std::vector<DetectedObject> out;
  std::vector<std::pair<std::int32_t, int>> votes;
  for (int l = 1; l < n; ++l) {
    const auto& idx = members[l];  // in cloud order, as refit saw them: boxes[l] is this object's box
    if (static_cast<int>(idx.size()) < c.min_points) continue;
    DetectedObject o;
    o.id = ObjectId{static_cast<std::int32_t>(out.size())};
    o.points_world.reserve(idx.size());
    o.z_min_m = std::numeric_limits<double>::infinity();
    o.z_max_m = -o.z_min_m;
    votes.clear();  // (vehicle, points): an object's points hit one or a few vehicles
    for (std::size_t i : idx) {
      const auto& p = cloud.points_world[i];
      o.points_world.push_back(p);
      o.z_min_m = std::min<double>(o.z_min_m, p.z());
      o.z_max_m = std::max<double>(o.z_max_m, p.z());
      if (i < cloud.tags.size() && cloud.tags[i].kind == HitKind::kVehicle) {
        const std::int32_t v = cloud.tags[i].vehicle.value;
        auto it = std::find_if(votes.begin(), votes.end(), [v](const auto& e) { return e.first == v; });
        if (it == votes.end()) votes.emplace_back(v, 1);
        else ++it->second;
      }
    }
    // The vehicle with most points; on a tie the lowest id.
    int best = 0;
    for (const auto& [v, k] : votes)
      if (k > best || (k == best && best > 0 && v < o.truth_vehicle.value)) { best = k; o.truth_vehicle = VehicleId{v}; }
    if (!spans_azimuth(o.points_world, s, c.min_azimuth_span_deg * kPi / 180.0)) continue;
    o.box = boxes[l];
    // Close up, the top beam passes a tall face just above the sensor: reaching over the sensor's
    // own height (a car's roof is below it) is as good as reaching tall_height_m.
    const double ground = map_ ? map_->ground_z(o.box.center.x(), o.box.center.y()) : 0.0;
    const double tall = std::min(c.tall_height_m, cloud.sensor_pose.translation().z() - ground + 0.1);
    // Only a face seen from low down is the near end of the body: a patch of roof seen over
    // something else may lie anywhere along it (a truck's view of the row ahead).
    if (c.tall_min_length_m > 0 && o.z_max_m - ground >= tall && o.z_min_m - ground <= c.tall_face_low_m)
      o.box = extend_away_from_sensor(o.box, s, c.tall_min_length_m);
    o.payload_bytes = static_cast<std::int64_t>(o.points_world.size()) * c.bytes_per_point;
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace autocast::perception
