# autocast_render: bird's-eye pictures and videos for humans (autocast render, autocast lidar --png).
# Tooling only: the simulation never links it, so OpenCV imgcodecs/videoio stay out of the runtime.
add_library(autocast_render
  render.cc
  bev_canvas.cc)
target_link_libraries(autocast_render
  PUBLIC autocast_perception autocast_core
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
target_include_directories(autocast_render PRIVATE ${OpenCV_INCLUDE_DIRS})

autocast_test(autocast_render_unit_tests
  SOURCES test/bev_canvas_test.cc
  LIBS autocast_render
  LABELS unit)
