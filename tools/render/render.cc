#include "tools/render/render.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace autocast::perception {

namespace {

struct View {
  Eigen::Vector2d centre;
  double mpp;
  int size;
  cv::Point px(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::lround((p.x() - centre.x()) / mpp + size / 2.0)),
            static_cast<int>(std::lround(size / 2.0 - (p.y() - centre.y()) / mpp))};
  }
};

// Jet-like ramp for t in [0, 1] (blue -> cyan -> yellow -> red), BGR.
cv::Scalar ramp(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4 * t - 3), 0.0, 1.0), g = std::clamp(1.5 - std::abs(4 * t - 2), 0.0, 1.0),
               b = std::clamp(1.5 - std::abs(4 * t - 1), 0.0, 1.0);
  return {255 * b, 255 * g, 255 * r};
}

// The shadow polygon of box b from p out to range: the two angular extreme corners and their
// projections to `range` along the same rays.
std::vector<cv::Point> shadow_polygon(const View& v, const OrientedBox2& b, const Eigen::Vector2d& p, double range) {
  const auto c = b.corners();
  const double a0 = std::atan2((b.center - p).y(), (b.center - p).x());
  int lo = 0, hi = 0;
  double amin = 1e9, amax = -1e9;
  for (int i = 0; i < 4; ++i) {
    const double a = wrap_angle(std::atan2((c[i] - p).y(), (c[i] - p).x()) - a0);
    if (a < amin) { amin = a; lo = i; }
    if (a > amax) { amax = a; hi = i; }
  }
  auto far = [&](const Eigen::Vector2d& q) -> Eigen::Vector2d { return p + (q - p).normalized() * range; };
  // Near side: the corners between lo and hi that face p, approximated by the two extremes and the box
  // centre's nearest corner (enough for a picture).
  int nearest = 0;
  for (int i = 1; i < 4; ++i)
    if ((c[i] - p).norm() < (c[nearest] - p).norm()) nearest = i;
  return {v.px(c[lo]), v.px(c[nearest]), v.px(c[hi]), v.px(far(c[hi])), v.px(far(c[lo]))};
}

}  // namespace

Status render_bev_png(const std::string& path, const RenderInput& in, const RenderOptions& o) {
  if (!(o.metres_per_pixel > 0) || !(o.half_extent_m > 0) || o.half_extent_m / o.metres_per_pixel > 8000)
    return Error{"render: metres_per_pixel=" + std::to_string(o.metres_per_pixel) + ", half_extent_m=" +
                 std::to_string(o.half_extent_m) + "; expected positive values and at most 16000 pixels"};
  View v;
  v.mpp = o.metres_per_pixel;
  v.size = static_cast<int>(std::ceil(2 * o.half_extent_m / o.metres_per_pixel));
  v.centre = in.cloud ? Eigen::Vector2d(in.cloud->sensor_pose.translation().head<2>()) : Eigen::Vector2d(0, 0);
  cv::Mat img(v.size, v.size, CV_8UC3, cv::Scalar(20, 20, 20));

  if (in.net) {
    for (const auto& j : in.net->junctions) {
      std::vector<cv::Point> poly;
      for (const auto& p : j.outline) poly.push_back(v.px(p));
      if (poly.size() >= 3) cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(60, 60, 60));
    }
    for (const auto& l : in.net->lanes)
      for (std::size_t i = 0; i + 1 < l.shape.size(); ++i) {
        const Eigen::Vector2d p = l.shape[i].head<2>(), q = l.shape[i + 1].head<2>();
        Eigen::Vector2d d = q - p;
        if (d.norm() < 1e-9) continue;
        d.normalize();
        const Eigen::Vector2d n(-d.y() * l.width_m / 2, d.x() * l.width_m / 2);
        const cv::Point quad[4] = {v.px(p + n), v.px(p - n), v.px(q - n), v.px(q + n)};
        cv::fillConvexPoly(img, quad, 4, cv::Scalar(60, 60, 60));
        cv::line(img, v.px(p + n), v.px(q + n), cv::Scalar(90, 90, 90), 1);
      }
    for (const auto& b : in.net->buildings) {
      std::vector<cv::Point> poly;
      for (const auto& p : b.footprint) poly.push_back(v.px(p));
      if (poly.size() >= 3) cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(40, 60, 95));
    }
  }
  if (o.shadows && in.cloud) {
    cv::Mat layer = img.clone();
    const Eigen::Vector2d s = in.cloud->sensor_pose.translation().head<2>();
    for (const auto& b : in.boxes) {
      if (b.contains(s)) continue;
      const auto poly = shadow_polygon(v, b, s, o.shadow_range_m);
      cv::fillPoly(layer, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(170, 60, 170));
    }
    cv::addWeighted(layer, 0.5, img, 0.5, 0, img);
  }
  if (o.truth_outlines && in.world) {
    for (const auto& veh : in.world->vehicles) {
      const auto c = veh.box().corners();
      std::vector<cv::Point> poly;
      for (const auto& p : c) poly.push_back(v.px(p));
      cv::polylines(img, poly, true, cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
    }
  }
  if (in.cloud) {
    const auto& pc = *in.cloud;
    const double zs = pc.sensor_pose.translation().z();
    for (std::size_t i = 0; i < pc.points_world.size(); ++i) {
      const auto& p = pc.points_world[i];
      cv::Scalar col;
      if (o.color == ColorBy::kHitKind && i < pc.tags.size()) {
        switch (pc.tags[i].kind) {
          case HitKind::kGround: col = cv::Scalar(90, 120, 90); break;
          case HitKind::kBuilding: col = cv::Scalar(60, 150, 230); break;
          case HitKind::kVehicle: col = cv::Scalar(80, 80, 255); break;
        }
      } else {
        col = ramp((p.z() - (zs - 2.0)) / 6.0);  // 0 at about the road, 1 at 6 m above it
      }
      const cv::Point q = v.px(p.head<2>().cast<double>());
      if (q.x >= 0 && q.y >= 0 && q.x < v.size && q.y < v.size) img.at<cv::Vec3b>(q) = cv::Vec3b(
          static_cast<std::uint8_t>(col[0]), static_cast<std::uint8_t>(col[1]), static_cast<std::uint8_t>(col[2]));
    }
    const cv::Point sp = v.px(pc.sensor_pose.translation().head<2>());
    cv::circle(img, sp, 4, cv::Scalar(255, 255, 255), cv::FILLED);
  }
  for (std::size_t k = 0; k < in.boxes.size(); ++k) {
    const auto c = in.boxes[k].corners();
    std::vector<cv::Point> poly;
    for (const auto& p : c) poly.push_back(v.px(p));
    cv::polylines(img, poly, true, cv::Scalar(80, 255, 80), 1, cv::LINE_AA);
    const int id = k < in.ids.size() ? in.ids[k] : static_cast<int>(k);
    cv::putText(img, std::to_string(id), v.px(in.boxes[k].center) + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(80, 255, 80), 1, cv::LINE_AA);
  }
  if (!in.title.empty())
    cv::putText(img, in.title, {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  cv::putText(img, "purple: occluded (object shadows)  green: objects  grey: true vehicles", {10, v.size - 12},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  try {
    if (!cv::imwrite(path, img)) return Error{"--png: cannot write '" + path + "'"};
  } catch (const cv::Exception& e) {
    return Error{"--png: cannot write '" + path + "': " + e.what()};
  }
  return ok_status();
}

}  // namespace autocast::perception
