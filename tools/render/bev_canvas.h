// Drawing surface for bird's-eye pictures and videos (autocast render): map-frame shapes (polygons,
// polylines, oriented boxes, dots, labels) onto an RGB image with y up, pixel-frame overlays (text,
// rectangles, a scale bar), side-by-side composition, and PNG / MP4 files. Plain types only: the
// OpenCV behind it stays in bev_canvas.cc.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/core/geometry.h"
#include "sim/core/status.h"

namespace autocast::perception {

struct Colour {
  std::uint8_t r = 0, g = 0, b = 0;
};

// 8-bit RGB, row-major, three bytes per pixel.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

enum class Stroke { kSolid, kDashed };

class BevCanvas {
 public:
  // The map rectangle [min_xy, max_xy] at metres_per_pixel (x right, y up).
  static Expected<BevCanvas> map(const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy, double metres_per_pixel,
                                 Colour background);
  // Pixels only (headers, legends): the map frame is the pixel frame with y down.
  static Expected<BevCanvas> pixels(int width, int height, Colour background);
  BevCanvas(BevCanvas&&) noexcept;
  BevCanvas& operator=(BevCanvas&&) noexcept;
  ~BevCanvas();

  int width() const;
  int height() const;
  double metres_per_pixel() const;
  // Where a map point lands (pixel frame, y down).
  Eigen::Vector2i to_pixel(const Eigen::Vector2d& map_xy) const;

  // Map frame. opacity < 1 blends the fill over what is already drawn.
  void fill_polygon(std::span<const Eigen::Vector2d> polygon, Colour c, double opacity = 1.0);
  void polyline(std::span<const Eigen::Vector2d> points, Colour c, int width_px = 1, bool closed = false,
                Stroke stroke = Stroke::kSolid);
  void fill_box(const OrientedBox2& box, Colour c, double opacity = 1.0);
  void outline_box(const OrientedBox2& box, Colour c, int width_px = 1);
  void dot(const Eigen::Vector2d& at, int radius_px, Colour c);
  // Pixel frame (origin top left, y down); y is the text baseline. A halo (the text drawn thicker in
  // that colour underneath) keeps it legible over any fill.
  void text(int x, int y, const std::string& text, Colour c, double scale = 0.5, int weight = 1,
            std::optional<Colour> halo = std::nullopt);
  void rect(int x0, int y0, int x1, int y1, Colour c, bool filled = true, double opacity = 1.0);
  // A bar of a round length (1, 2, 5 x 10^k metres) near target_px long, labelled, left end at (x, y).
  void scale_bar(int x, int y, int target_px, Colour c);

  Image image() const;

  struct Impl;

 private:
  explicit BevCanvas(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Width and height above the baseline, in pixels, of `text` drawn at `scale` (to lay out labels).
int text_width_px(const std::string& text, double scale = 0.5, int weight = 1);
int text_height_px(const std::string& text, double scale = 0.5, int weight = 1);

// Images left to right (tops aligned) or top to bottom (left aligned), gap_px of `gap` between them;
// the rest of the bounding rectangle is `gap` too.
Image side_by_side(const std::vector<Image>& images, int gap_px, Colour gap);
Image stacked(const std::vector<Image>& images, int gap_px, Colour gap);
// Pads right and bottom by one pixel where needed so both sides are even (H.264 needs even sizes).
Image even_sized(const Image& image, Colour pad);

// PNG via OpenCV; Error names the file.
Status write_png(const std::string& path, const Image& image);
Expected<Image> read_image(const std::string& path);

// An MP4 file frame by frame (H.264 'avc1' where OpenCV's FFmpeg has an encoder, else MPEG-4 'mp4v').
// Every frame must have the size given to open().
class Mp4Writer {
 public:
  static Expected<Mp4Writer> open(const std::string& path, int width, int height, double fps);
  Mp4Writer(Mp4Writer&&) noexcept;
  Mp4Writer& operator=(Mp4Writer&&) noexcept;
  ~Mp4Writer();
  Status add(const Image& frame);
  Status close();  // flushes; the file is complete afterwards
  const std::string& codec() const;

  struct Impl;

 private:
  explicit Mp4Writer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct VideoInfo {
  int frames = 0;  // frames actually decoded
  int width = 0;
  int height = 0;
  double fps = 0.0;
};
// Decodes the whole video; Error when it cannot be opened or holds no frame.
Expected<VideoInfo> read_video_info(const std::string& path);

}  // namespace autocast::perception
