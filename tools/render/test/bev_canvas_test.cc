// The bird's-eye canvas and its PNG / MP4 files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "tools/render/bev_canvas.h"

namespace autocast::perception {
namespace {

namespace fs = std::filesystem;

std::array<std::uint8_t, 3> pixel(const Image& im, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * im.width + x) * 3;
  return {im.rgb[i], im.rgb[i + 1], im.rgb[i + 2]};
}

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "autocast_bev_canvas_test";
  fs::create_directories(dir);
  fs::remove(dir / name);
  return dir / name;
}

TEST(BevCanvas, MapsTheMapFrameWithYUpAndBlendsTranslucentFills) {
  auto c = BevCanvas::map({0, 0}, {100, 50}, 0.5, {255, 255, 255});
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->width(), 200);
  EXPECT_EQ(c->height(), 100);
  // A red square in the lower-left map quarter lands at the bottom-left of the image.
  const std::vector<Eigen::Vector2d> square = {{5, 5}, {20, 5}, {20, 20}, {5, 20}};
  c->fill_polygon(square, {255, 0, 0});
  // Half-transparent blue over the upper right.
  const std::vector<Eigen::Vector2d> upper = {{60, 30}, {90, 30}, {90, 45}, {60, 45}};
  c->fill_polygon(upper, {0, 0, 255}, 0.5);
  const Image im = c->image();
  EXPECT_EQ(pixel(im, 25, 75), (std::array<std::uint8_t, 3>{255, 0, 0}));   // map (12.5, 12.5)
  EXPECT_EQ(pixel(im, 25, 25), (std::array<std::uint8_t, 3>{255, 255, 255}));  // map (12.5, 37.5)
  const auto blue = pixel(im, 150, 25);                                        // map (75, 37.5)
  EXPECT_NEAR(blue[0], 128, 2);
  EXPECT_NEAR(blue[2], 255, 1);
  EXPECT_FALSE(BevCanvas::map({0, 0}, {0, 10}, 0.5, {}).ok());
}

TEST(BevCanvas, ComposesAndRoundTripsThroughPng) {
  auto a = BevCanvas::pixels(30, 20, {10, 20, 30});
  auto b = BevCanvas::pixels(40, 25, {200, 100, 50});
  ASSERT_TRUE(a.ok() && b.ok());
  const Image row = side_by_side({a->image(), b->image()}, 4, {255, 255, 255});
  EXPECT_EQ(row.width, 74);
  EXPECT_EQ(row.height, 25);
  EXPECT_EQ(pixel(row, 40, 10), (std::array<std::uint8_t, 3>{200, 100, 50}));
  const Image col = even_sized(stacked({a->image(), b->image()}, 3, {0, 0, 0}), {0, 0, 0});
  EXPECT_EQ(col.width, 40);
  EXPECT_EQ(col.height, 48);
  const fs::path png = temp_file("row.png");
  ASSERT_TRUE(write_png(png.string(), row).ok());
  auto back = read_image(png.string());
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->rgb, row.rgb);
  EXPECT_FALSE(write_png("/nonexistent/dir/x.png", row).ok());
}

TEST(Mp4Writer, WritesFramesThatReadBack) {
  const fs::path mp4 = temp_file("clip.mp4");
  auto w = Mp4Writer::open(mp4.string(), 64, 48, 10.0);
  ASSERT_TRUE(w.ok()) << w.error().message;
  for (int i = 0; i < 12; ++i) {
    auto c = BevCanvas::pixels(64, 48, {static_cast<std::uint8_t>(20 * i), 0, 0});
    ASSERT_TRUE(w->add(c->image()).ok());
  }
  auto wrong = BevCanvas::pixels(10, 10, {});
  EXPECT_FALSE(w->add(wrong->image()).ok());
  ASSERT_TRUE(w->close().ok());
  auto info = read_video_info(mp4.string());
  ASSERT_TRUE(info.ok()) << info.error().message;
  EXPECT_EQ(info->frames, 12);
  EXPECT_EQ(info->width, 64);
  EXPECT_EQ(info->height, 48);
  EXPECT_NEAR(info->fps, 10.0, 1e-6);
  EXPECT_FALSE(Mp4Writer::open(mp4.string(), 63, 48, 10.0).ok());  // odd width
  EXPECT_FALSE(read_video_info(temp_file("none.mp4").string()).ok());
}

}  // namespace
}  // namespace autocast::perception
