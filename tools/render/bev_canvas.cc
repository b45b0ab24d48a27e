#include "tools/render/bev_canvas.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace autocast::perception {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// OpenCV stores BGR.
cv::Scalar bgr(Colour c) { return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)}; }

cv::Mat to_mat(const Image& im) {
  cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.rgb.data()));
  cv::Mat out;
  cv::cvtColor(rgb, out, cv::COLOR_RGB2BGR);
  return out;
}

Image from_mat(const cv::Mat& bgr_mat) {
  Image im;
  im.width = bgr_mat.cols;
  im.height = bgr_mat.rows;
  im.rgb.resize(static_cast<std::size_t>(im.width) * im.height * 3);
  cv::Mat rgb(im.height, im.width, CV_8UC3, im.rgb.data());
  cv::cvtColor(bgr_mat, rgb, cv::COLOR_BGR2RGB);
  return im;
}

// Calls draw(target, origin) on the image itself (origin 0) or, for opacity < 1, on a copy of the
// touched rectangle (origin = its top left, to subtract) that is then blended back at `opacity`.
template <class Draw>
void blended(cv::Mat& img, cv::Rect touched, double opacity, Draw draw) {
  if (opacity >= 1.0) {
    draw(img, cv::Point(0, 0));
    return;
  }
  touched &= cv::Rect(0, 0, img.cols, img.rows);
  if (touched.empty()) return;
  cv::Mat roi = img(touched);
  cv::Mat layer = roi.clone();
  draw(layer, touched.tl());
  cv::addWeighted(layer, opacity, roi, 1.0 - opacity, 0, roi);
}

}  // namespace

struct BevCanvas::Impl {
  cv::Mat img;
  Eigen::Vector2d min_xy{0, 0};
  double top_y = 0;       // map y of pixel row 0
  double mpp = 1.0;
  bool pixel_frame = false;

  cv::Point px(const Eigen::Vector2d& p) const {
    if (pixel_frame) return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
    return {static_cast<int>(std::lround((p.x() - min_xy.x()) / mpp)), static_cast<int>(std::lround((top_y - p.y()) / mpp))};
  }
  std::vector<cv::Point> pts(std::span<const Eigen::Vector2d> ps) const {
    std::vector<cv::Point> out;
    out.reserve(ps.size());
    for (const auto& p : ps) out.push_back(px(p));
    return out;
  }
};

BevCanvas::BevCanvas(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BevCanvas::BevCanvas(BevCanvas&&) noexcept = default;
BevCanvas& BevCanvas::operator=(BevCanvas&&) noexcept = default;
BevCanvas::~BevCanvas() = default;

Expected<BevCanvas> BevCanvas::map(const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy, double mpp, Colour bg) {
  const Eigen::Vector2d size = max_xy - min_xy;
  if (!(mpp > 0) || !(size.x() > 0) || !(size.y() > 0) || size.x() / mpp > 8000 || size.y() / mpp > 8000)
    return Error{"canvas: a map rectangle " + std::to_string(size.x()) + " x " + std::to_string(size.y()) + " m at " +
                 std::to_string(mpp) + " m/px; expected a positive size of at most 8000 pixels a side"};
  auto impl = std::make_unique<Impl>();
  impl->img = cv::Mat(static_cast<int>(std::ceil(size.y() / mpp)), static_cast<int>(std::ceil(size.x() / mpp)), CV_8UC3, bgr(bg));
  impl->min_xy = min_xy;
  impl->top_y = max_xy.y();
  impl->mpp = mpp;
  return BevCanvas(std::move(impl));
}

Expected<BevCanvas> BevCanvas::pixels(int width, int height, Colour bg) {
  if (width <= 0 || height <= 0 || width > 16000 || height > 16000)
    return Error{"canvas: " + std::to_string(width) + " x " + std::to_string(height) + " pixels; expected 1..16000 a side"};
  auto impl = std::make_unique<Impl>();
  impl->img = cv::Mat(height, width, CV_8UC3, bgr(bg));
  impl->pixel_frame = true;
  return BevCanvas(std::move(impl));
}

int BevCanvas::width() const { return impl_->img.cols; }
int BevCanvas::height() const { return impl_->img.rows; }
double BevCanvas::metres_per_pixel() const { return impl_->mpp; }

Eigen::Vector2i BevCanvas::to_pixel(const Eigen::Vector2d& map_xy) const {
  const cv::Point p = impl_->px(map_xy);
  return {p.x, p.y};
}

void BevCanvas::fill_polygon(std::span<const Eigen::Vector2d> polygon, Colour c, double opacity) {
  if (polygon.size() < 3) return;
  const auto poly = impl_->pts(polygon);
  blended(impl_->img, cv::boundingRect(poly) + cv::Size(2, 2) - cv::Point(1, 1), opacity, [&](cv::Mat& m, cv::Point origin) {
    std::vector<cv::Point> local = poly;
    for (auto& p : local) p -= origin;
    cv::fillPoly(m, std::vector<std::vector<cv::Point>>{local}, bgr(c), cv::LINE_AA);
  });
}

void BevCanvas::polyline(std::span<const Eigen::Vector2d> points, Colour c, int width_px, bool closed, Stroke stroke) {
  if (points.size() < 2) return;
  const auto p = impl_->pts(points);
  if (stroke == Stroke::kSolid) {
    cv::polylines(impl_->img, p, closed, bgr(c), width_px, cv::LINE_AA);
    return;
  }
  // Dashes of 8 px with 6 px gaps, continued across vertices.
  constexpr double kOn = 8, kOff = 6;
  double phase = 0;
  const std::size_t n = closed ? p.size() : p.size() - 1;
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Point2d a = p[i], b = p[(i + 1) % p.size()];
    const double len = cv::norm(b - a);
    double s = 0;
    while (s < len) {
      const bool on = phase < kOn;
      const double step = std::min(len - s, on ? kOn - phase : kOn + kOff - phase);
      if (on) {
        const cv::Point2d q0 = a + (b - a) * (s / len), q1 = a + (b - a) * ((s + step) / len);
        cv::line(impl_->img, cv::Point(cvRound(q0.x), cvRound(q0.y)), cv::Point(cvRound(q1.x), cvRound(q1.y)), bgr(c),
                 width_px, cv::LINE_AA);
      }
      s += step;
      phase = std::fmod(phase + step, kOn + kOff);
    }
  }
}

void BevCanvas::fill_box(const OrientedBox2& box, Colour c, double opacity) {
  const auto corners = box.corners();
  fill_polygon(corners, c, opacity);
}

void BevCanvas::outline_box(const OrientedBox2& box, Colour c, int width_px) {
  const auto corners = box.corners();
  polyline(corners, c, width_px, true);
}

void BevCanvas::dot(const Eigen::Vector2d& at, int radius_px, Colour c) {
  cv::circle(impl_->img, impl_->px(at), radius_px, bgr(c), cv::FILLED, cv::LINE_AA);
}

void BevCanvas::text(int x, int y, const std::string& s, Colour c, double scale, int weight, std::optional<Colour> halo) {
  if (halo) cv::putText(impl_->img, s, {x, y}, kFont, scale, bgr(*halo), weight + 3, cv::LINE_AA);
  cv::putText(impl_->img, s, {x, y}, kFont, scale, bgr(c), weight, cv::LINE_AA);
}

void BevCanvas::rect(int x0, int y0, int x1, int y1, Colour c, bool filled, double opacity) {
  const cv::Rect r(cv::Point(x0, y0), cv::Point(x1, y1));
  blended(impl_->img, r, opacity, [&](cv::Mat& m, cv::Point origin) {
    cv::rectangle(m, r - origin, bgr(c), filled ? cv::FILLED : 1);
  });
}

void BevCanvas::scale_bar(int x, int y, int target_px, Colour c) {
  const double target_m = target_px * impl_->mpp;
  double unit = std::pow(10.0, std::floor(std::log10(target_m)));
  for (double k : {5.0, 2.0, 1.0})
    if (k * unit <= target_m) {
      unit *= k;
      break;
    }
  const int len = static_cast<int>(std::lround(unit / impl_->mpp));
  cv::rectangle(impl_->img, {x, y - 4}, {x + len, y}, bgr(c), cv::FILLED);
  cv::line(impl_->img, {x, y - 9}, {x, y}, bgr(c), 2);
  cv::line(impl_->img, {x + len, y - 9}, {x + len, y}, bgr(c), 2);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g m", unit);
  text(x + len + 8, y, buf, c, 0.45, 1);
}

Image BevCanvas::image() const { return from_mat(impl_->img); }

int text_width_px(const std::string& s, double scale, int weight) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, weight, &baseline).width;
}

int text_height_px(const std::string& s, double scale, int weight) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, weight, &baseline).height;
}

namespace {
Image compose(const std::vector<Image>& images, int gap, Colour bg, bool horizontal) {
  int w = 0, h = 0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const int g = i == 0 ? 0 : gap;
    if (horizontal) {
      w += g + images[i].width;
      h = std::max(h, images[i].height);
    } else {
      h += g + images[i].height;
      w = std::max(w, images[i].width);
    }
  }
  cv::Mat out(std::max(h, 1), std::max(w, 1), CV_8UC3, bgr(bg));
  int at = 0;
  for (const auto& im : images) {
    const cv::Rect where = horizontal ? cv::Rect(at, 0, im.width, im.height) : cv::Rect(0, at, im.width, im.height);
    to_mat(im).copyTo(out(where));
    at += (horizontal ? im.width : im.height) + gap;
  }
  return from_mat(out);
}
}  // namespace

Image side_by_side(const std::vector<Image>& images, int gap_px, Colour gap) { return compose(images, gap_px, gap, true); }
Image stacked(const std::vector<Image>& images, int gap_px, Colour gap) { return compose(images, gap_px, gap, false); }

Image even_sized(const Image& im, Colour pad) {
  if (im.width % 2 == 0 && im.height % 2 == 0) return im;
  cv::Mat out;
  cv::copyMakeBorder(to_mat(im), out, 0, im.height % 2, 0, im.width % 2, cv::BORDER_CONSTANT, bgr(pad));
  return from_mat(out);
}

Status write_png(const std::string& path, const Image& image) {
  try {
    if (!cv::imwrite(path, to_mat(image), {cv::IMWRITE_PNG_COMPRESSION, 6}))
      return Error{"cannot write PNG '" + path + "'"};
  } catch (const cv::Exception& e) {
    return Error{"cannot write PNG '" + path + "': " + e.what()};
  }
  return ok_status();
}

Expected<Image> read_image(const std::string& path) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) return Error{"cannot decode image '" + path + "'"};
  return from_mat(m);
}

struct Mp4Writer::Impl {
  cv::VideoWriter writer;
  std::string path;
  std::string codec;
  cv::Size size;
};

Mp4Writer::Mp4Writer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Mp4Writer::Mp4Writer(Mp4Writer&&) noexcept = default;
Mp4Writer& Mp4Writer::operator=(Mp4Writer&&) noexcept = default;
Mp4Writer::~Mp4Writer() = default;

Expected<Mp4Writer> Mp4Writer::open(const std::string& path, int width, int height, double fps) {
  if (width <= 0 || height <= 0 || width % 2 || height % 2 || !(fps > 0))
    return Error{"video '" + path + "': " + std::to_string(width) + " x " + std::to_string(height) + " at " +
                 std::to_string(fps) + " fps; expected even positive sizes and fps > 0"};
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->size = {width, height};
  for (const char* codec : {"avc1", "mp4v"}) {
    try {
      impl->writer.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(codec[0], codec[1], codec[2], codec[3]), fps, impl->size);
    } catch (const cv::Exception&) {
      continue;
    }
    if (impl->writer.isOpened()) {
      impl->codec = codec;
      return Mp4Writer(std::move(impl));
    }
  }
  return Error{"cannot open video '" + path + "' for writing (OpenCV FFmpeg with neither avc1 nor mp4v)"};
}

Status Mp4Writer::add(const Image& frame) {
  if (frame.width != impl_->size.width || frame.height != impl_->size.height)
    return Error{"video '" + impl_->path + "': a frame of " + std::to_string(frame.width) + " x " +
                 std::to_string(frame.height) + "; expected " + std::to_string(impl_->size.width) + " x " +
                 std::to_string(impl_->size.height)};
  impl_->writer.write(to_mat(frame));
  return ok_status();
}

Status Mp4Writer::close() {
  impl_->writer.release();
  return ok_status();
}

const std::string& Mp4Writer::codec() const { return impl_->codec; }

Expected<VideoInfo> read_video_info(const std::string& path) {
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  if (!cap.isOpened()) return Error{"cannot open video '" + path + "'"};
  VideoInfo info;
  info.fps = cap.get(cv::CAP_PROP_FPS);
  cv::Mat frame;
  while (cap.read(frame)) {
    if (info.frames == 0) {
      info.width = frame.cols;
      info.height = frame.rows;
    }
    ++info.frames;
  }
  if (info.frames == 0) return Error{"video '" + path + "' holds no decodable frame"};
  return info;
}

}  // namespace autocast::perception
