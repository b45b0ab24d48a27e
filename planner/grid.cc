#include "planner/grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sim/core/check.h"

namespace autocast::planner {

DrivableGrid::DrivableGrid(Eigen::Vector2d min_xy, Eigen::Vector2d max_xy, double cell_m) { reset(min_xy, max_xy, cell_m); }

void DrivableGrid::reset(Eigen::Vector2d min_xy, Eigen::Vector2d max_xy, double cell_m) {
  AC_CHECK(cell_m > 0);
  origin_ = min_xy, cell_m_ = cell_m, inv_cell_ = 1.0 / cell_m;
  nx_ = std::max(1, static_cast<int>(std::ceil((max_xy.x() - min_xy.x()) / cell_m)));
  ny_ = std::max(1, static_cast<int>(std::ceil((max_xy.y() - min_xy.y()) / cell_m)));
  const std::size_t n = static_cast<std::size_t>(nx_) * ny_;
  // A window a little larger than the last would reallocate (and page-fault) everything: headroom.
  if (!cells_.empty() && cells_.capacity() < n) cells_.reserve(n + n / 4), blocked_.reserve(n + n / 4);
  cells_.assign(n, Cell{});
  blocked_.assign(n, 0);
  marked_.clear();
  hard_blocked_ = 0;
}

double grid_cells(Eigen::Vector2d min_xy, Eigen::Vector2d max_xy, double cell_m) {
  return std::ceil((max_xy.x() - min_xy.x()) / cell_m) * std::ceil((max_xy.y() - min_xy.y()) / cell_m);
}

RoadRaster::RoadRaster(const RoadNetwork& net) {
  for (const auto& lane : net.lanes) {
    if (!lane.allows_cars || lane.shape.size() < 2) continue;
    Strip s;
    for (const auto& p : lane.shape) s.line.emplace_back(p.x(), p.y());
    s.width_m = lane.width_m;
    s.lo = s.hi = s.line.front();
    for (const auto& p : s.line) s.lo = s.lo.cwiseMin(p), s.hi = s.hi.cwiseMax(p);
    // add_lane's strips reach half a width across and (at joints) half a width along the line.
    const Eigen::Vector2d r = Eigen::Vector2d::Constant(lane.width_m + 1e-3);
    s.lo -= r, s.hi += r;
    lanes_.push_back(std::move(s));
  }
  for (const auto& j : net.junctions) {
    if (j.outline.size() < 3) continue;
    Area a{j.outline, j.outline.front(), j.outline.front()};
    for (const auto& p : a.polygon) a.lo = a.lo.cwiseMin(p), a.hi = a.hi.cwiseMax(p);
    areas_.push_back(std::move(a));
  }
}

Expected<DrivableGrid> RoadRaster::grid(Eigen::Vector2d min_xy, Eigen::Vector2d max_xy, double cell_m,
                                        std::int64_t max_cells, const std::string& advice) const {
  DrivableGrid g;
  AC_TRY(fill(g, min_xy, max_xy, cell_m, max_cells, advice));
  return g;
}

Status RoadRaster::fill(DrivableGrid& g, Eigen::Vector2d min_xy, Eigen::Vector2d max_xy, double cell_m,
                        std::int64_t max_cells, const std::string& advice) const {
  if (!(cell_m > 0)) return Error{"planner grid: cell_m = " + std::to_string(cell_m) + ", expected > 0"};
  if (!(max_xy.x() > min_xy.x() && max_xy.y() > min_xy.y()))
    return Error{"planner grid: empty area, expected max_xy > min_xy"};
  const double cells = grid_cells(min_xy, max_xy, cell_m);
  if (cells > static_cast<double>(max_cells))
    return Error{"planner grid: " + std::to_string(static_cast<std::int64_t>(cells)) + " cells exceed the limit of " +
                 std::to_string(max_cells) + "; " + advice};
  g.reset(min_xy, max_xy, cell_m);
  // Pieces that miss the grid (which reaches up to a cell past max_xy) mark no cell: skipping them
  // changes nothing but the time.
  const Eigen::Vector2d top = g.origin() + cell_m * Eigen::Vector2d(g.nx(), g.ny());
  const auto overlaps = [&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    return lo.x() <= top.x() && lo.y() <= top.y() && hi.x() >= min_xy.x() && hi.y() >= min_xy.y();
  };
  for (const auto& s : lanes_)
    if (overlaps(s.lo, s.hi)) g.add_lane(s.line, s.width_m);
  for (const auto& a : areas_)
    if (overlaps(a.lo, a.hi)) g.add_open_area(a.polygon);
  return ok_status();
}

Expected<DrivableGrid> DrivableGrid::from_network(const RoadNetwork& net, Eigen::Vector2d min_xy, Eigen::Vector2d max_xy,
                                                  double cell_m, std::int64_t max_cells) {
  return RoadRaster(net).grid(min_xy, max_xy, cell_m, max_cells);
}

Eigen::Vector2d DrivableGrid::center(int ix, int iy) const {
  return origin_ + Eigen::Vector2d((ix + 0.5) * cell_m_, (iy + 0.5) * cell_m_);
}

namespace {
// Calls f(cell index, cell centre) for every cell whose centre lies inside the box.
template <class F>
void for_cells_in_box(const DrivableGrid& g, const OrientedBox2& box, F&& f) {
  const auto corners = box.corners();
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& c : corners) {
    x0 = std::min(x0, c.x()), x1 = std::max(x1, c.x());
    y0 = std::min(y0, c.y()), y1 = std::max(y1, c.y());
  }
  const int ix0 = std::max(0, static_cast<int>(std::floor((x0 - g.origin().x()) / g.cell_m())));
  const int iy0 = std::max(0, static_cast<int>(std::floor((y0 - g.origin().y()) / g.cell_m())));
  const int ix1 = std::min(g.nx() - 1, static_cast<int>(std::floor((x1 - g.origin().x()) / g.cell_m())));
  const int iy1 = std::min(g.ny() - 1, static_cast<int>(std::floor((y1 - g.origin().y()) / g.cell_m())));
  for (int iy = iy0; iy <= iy1; ++iy)
    for (int ix = ix0; ix <= ix1; ++ix) {
      const Eigen::Vector2d c = g.center(ix, iy);
      if (box.contains(c)) f(g.index(ix, iy), c);
    }
}
}  // namespace

void DrivableGrid::add_lane(const std::vector<Eigen::Vector2d>& line, double width_m) {
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d a = line[i], b = line[i + 1];
    const double len = (b - a).norm();
    if (len < 1e-6) continue;
    const Eigen::Vector2d f = (b - a) / len;
    // Interior joints are overlapped by half a width so the outside of a bend has no gaps; the lane's
    // own ends are not extended (they meet junction lanes there).
    const double ext0 = i > 0 ? width_m / 2 : 0.0;
    const double ext1 = i + 2 < line.size() ? width_m / 2 : 0.0;
    const Eigen::Vector2d c = (a - ext0 * f + b + ext1 * f) / 2;
    const double heading = std::atan2(f.y(), f.x());
    // A hair of extra length so that abutting lanes leave no unmarked row of cells between them.
    const OrientedBox2 strip{c, len + ext0 + ext1 + 1e-6, width_m, heading};
    for_cells_in_box(*this, strip, [&](int cell, const Eigen::Vector2d&) {
      Cell& k = cells_[cell];
      for (int j = 0; j < k.lanes; ++j)
        if (std::abs(wrap_angle(k.heading_rad[j] - heading)) < 0.2) return;  // same direction already known
      if (k.lanes < kMaxLanesPerCell) k.heading_rad[k.lanes++] = static_cast<float>(heading);
    });
  }
}

void DrivableGrid::add_open_area(const std::vector<Eigen::Vector2d>& poly) {
  double x0 = poly[0].x(), x1 = x0, y0 = poly[0].y(), y1 = y0;
  for (const auto& p : poly) x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
  const int ix0 = std::max(0, static_cast<int>(std::floor((x0 - origin_.x()) / cell_m_)));
  const int iy0 = std::max(0, static_cast<int>(std::floor((y0 - origin_.y()) / cell_m_)));
  const int ix1 = std::min(nx_ - 1, static_cast<int>(std::floor((x1 - origin_.x()) / cell_m_)));
  const int iy1 = std::min(ny_ - 1, static_cast<int>(std::floor((y1 - origin_.y()) / cell_m_)));
  for (int iy = iy0; iy <= iy1; ++iy)
    for (int ix = ix0; ix <= ix1; ++ix) {
      const Eigen::Vector2d c = center(ix, iy);
      bool inside = false;  // even-odd rule
      for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
        const auto& a = poly[i];
        const auto& b = poly[j];
        if ((a.y() > c.y()) != (b.y() > c.y()) && c.x() < (b.x() - a.x()) * (c.y() - a.y()) / (b.y() - a.y()) + a.x())
          inside = !inside;
      }
      if (inside) cells_[index(ix, iy)].open = true;
    }
}

int DrivableGrid::keep_off_road_edge(double inset_m) {
  if (!(inset_m > 0)) return 0;
  const int reach = static_cast<int>(std::floor((inset_m + cell_m_ / 2) / cell_m_));
  const double reach2 = std::pow((inset_m + cell_m_ / 2) / cell_m_, 2);
  const auto off_road = [&](int ix, int iy) { return in_bounds(ix, iy) && !drivable(index(ix, iy)); };
  std::vector<char>& remove = scratch_;
  if (!remove.empty() && remove.capacity() < cells_.size()) remove.reserve(cells_.capacity());
  remove.assign(cells_.size(), 0);
  for (int iy = 0; iy < ny_; ++iy)
    for (int ix = 0; ix < nx_; ++ix) {
      if (!drivable(index(ix, iy))) continue;
      for (int dy = -reach; dy <= reach && !remove[index(ix, iy)]; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          if (dx * dx + dy * dy > reach2 || (dx == 0 && dy == 0) || !off_road(ix + dx, iy + dy)) continue;
          // An edge is off-road beyond as well (one step further out); a lone unmarked cell is a gap.
          const int sx = (dx > 0) - (dx < 0), sy = (dy > 0) - (dy < 0);
          if (!in_bounds(ix + dx + sx, iy + dy + sy) || off_road(ix + dx + sx, iy + dy + sy)) {
            remove[index(ix, iy)] = 1;
            break;
          }
        }
    }
  int n = 0;
  for (std::size_t i = 0; i < cells_.size(); ++i)
    if (remove[i]) cells_[i].lanes = 0, cells_[i].open = false, ++n;
  return n;
}

Travel DrivableGrid::travel(int cell, double heading_rad, double tolerance_rad) const {
  const Cell& k = cells_[cell];
  if (k.open) return Travel::kWith;
  Travel best = Travel::kNone;
  for (int j = 0; j < k.lanes; ++j) {
    const double diff = std::abs(wrap_angle(heading_rad - k.heading_rad[j]));
    if (diff <= tolerance_rad) return Travel::kWith;
    if (kPi - diff <= tolerance_rad) best = Travel::kOncoming;
  }
  return best;
}

// Only the cells marked since the last clear: per tick, the obstacle layer costs what the objects
// cover, not the grid's size (a window round the ego is larger than a short route's grid).
void DrivableGrid::clear_obstacles() {
  for (const int cell : marked_) blocked_[cell] = 0;
  marked_.clear();
  hard_blocked_ = 0;
}

BodyDiscs body_discs(double length_m, double width_m) {
  const double l = std::max(length_m, 0.0), w = std::max(width_m, 0.0);
  return BodyDiscs{l / 3, std::hypot(l / 6, w / 2)};
}

void DrivableGrid::block_box(const OrientedBox2& box, bool hard) { block_box(box, 0.0, hard); }

void DrivableGrid::block_box(const OrientedBox2& box, double radius_m, bool hard) {
  const std::uint8_t v = hard ? 2 : 1;
  OrientedBox2 grown = box;
  grown.length_m += 2 * radius_m;
  grown.width_m += 2 * radius_m;
  const Eigen::Vector2d axis(std::cos(box.heading_rad), std::sin(box.heading_rad));
  for_cells_in_box(*this, grown, [&](int cell, const Eigen::Vector2d& c) {
    // The box grown by a disc, not by a rectangle: the planner's body discs need radius_m from the
    // box, and a square-grown corner blocked 0.4 m more than that diagonally (a car pulled out
    // round a truck's rear corner found every way past it blocked when the box moved 0.1 m).
    const Eigen::Vector2d r = c - box.center;
    const double along = std::max(0.0, std::abs(r.dot(axis)) - box.length_m / 2);
    const double across = std::max(0.0, std::abs(axis.x() * r.y() - axis.y() * r.x()) - box.width_m / 2);
    if (along * along + across * across > radius_m * radius_m || blocked_[cell] >= v) return;
    if (blocked_[cell] == 0) marked_.push_back(cell);
    if (v == 2) ++hard_blocked_;
    blocked_[cell] = v;
  });
}

void DrivableGrid::block_tracks(const std::vector<perception::Track>& tracks, Time now, const ObstacleParams& p) {
  for (const auto& t : tracks) {
    if (t.velocity_mps.norm() >= p.moving_speed_mps) continue;
    const double stale_s = std::max(0.0, t.shared ? t.age.seconds() : (now - t.last_update).seconds());
    const double grow = p.body_radius_m + p.clearance_m + (t.shared ? stale_s * p.speed_uncertainty_mps : 0.0);
    OrientedBox2 b = t.box;
    b.center += t.velocity_mps * stale_s;
    block_box(b, grow, true);
    block_box(b, grow + p.margin_m, false);
  }
}

int DrivableGrid::blocked_count() const {
  return hard_blocked_;
}

RouteField::RouteField(const DrivableGrid& g, const ReferencePath& ref, double corridor_m) { build(g, ref, corridor_m); }

void RouteField::build(const DrivableGrid& g, const ReferencePath& ref, double corridor_m) {
  const std::size_t n = static_cast<std::size_t>(g.nx()) * g.ny();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (!s_.empty() && s_.capacity() < n)  // rebuilt for a larger window: headroom (DrivableGrid::reset)
    for (auto* v : {&s_, &d_, &h_, &w_, &cos_, &sin_, &best_}) v->reserve(n + n / 4);
  s_.assign(n, nan), d_.assign(n, nan), h_.assign(n, nan), w_.assign(n, nan), cos_.assign(n, nan), sin_.assign(n, nan);
  std::vector<float>& best = best_;
  best.assign(n, std::numeric_limits<float>::infinity());
  const auto& pts = ref.points();
  const auto& s = ref.s();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Eigen::Vector2d a = pts[i], b = pts[i + 1];
    const double len = s[i + 1] - s[i];
    const Eigen::Vector2d f = (b - a) / len;
    const double heading = std::atan2(f.y(), f.x());
    // The first and last segments extend past the path ends so cells there still get an (s, d).
    const double ext0 = i == 0 ? corridor_m : corridor_m / 2;
    const double ext1 = i + 2 == pts.size() ? corridor_m : corridor_m / 2;
    const OrientedBox2 box{(a - ext0 * f + b + ext1 * f) / 2, len + ext0 + ext1, 2 * corridor_m, heading};
    for_cells_in_box(g, box, [&](int cell, const Eigen::Vector2d& c) {
      const Eigen::Vector2d r = c - a;
      const double t = std::clamp(r.dot(f), i == 0 ? -corridor_m : 0.0, i + 2 == pts.size() ? len + corridor_m : len);
      const Eigen::Vector2d q = a + t * f;
      const double dist = (c - q).norm();
      if (dist >= best[cell]) return;
      best[cell] = static_cast<float>(dist);
      s_[cell] = static_cast<float>(s[i] + t);
      d_[cell] = static_cast<float>(f.x() * r.y() - f.y() * r.x());
      h_[cell] = static_cast<float>(heading);
      cos_[cell] = static_cast<float>(f.x());
      sin_[cell] = static_cast<float>(f.y());
      w_[cell] = static_cast<float>(ref.widths_m()[i] / 2);
    });
  }
}

Eigen::Vector2d RouteField::exact_sd(const DrivableGrid& g, int cell, const Eigen::Vector2d& p) const {
  const int ix = cell % g.nx(), iy = cell / g.nx();
  const Eigen::Vector2d off = p - g.center(ix, iy);
  const double c = cos_[cell], s = sin_[cell];
  return {s_[cell] + c * off.x() + s * off.y(), d_[cell] - s * off.x() + c * off.y()};
}

}  // namespace autocast::planner
