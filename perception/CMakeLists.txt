# Perception: Embree LiDAR scene, object extraction, tracking, visibility/relevance, fusion.
add_library(autocast_perception
  scene.cc
  lidar.cc
  objects.cc
  tracking.cc
  spatial.cc
  fusion.cc
  plausibility.cc
  truth.cc
  visible_area.cc
  synthetic.cc)
target_link_libraries(autocast_perception
  PUBLIC autocast_core Threads::Threads
  PRIVATE embree opencv_core opencv_imgproc)
target_include_directories(autocast_perception PRIVATE ${OpenCV_INCLUDE_DIRS})

autocast_test(autocast_perception_tests
  SOURCES test/scene_test.cc test/lidar_test.cc test/objects_test.cc test/tracking_test.cc
          test/spatial_test.cc test/fusion_test.cc test/visible_area_test.cc test/plausibility_test.cc
  LIBS autocast_perception
  LABELS unit)
