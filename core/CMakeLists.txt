# core: shared vocabulary types (angles, poses, random streams, images, object descriptions,
# errors, atomic output, logging). Everything else depends on it; it depends on nothing of ours.
add_library(graspcue_core STATIC
  angles.cpp
  atomic_file.cpp
  image.cpp
  log.cpp
  object.cpp
  polygon.cpp
  rng.cpp
  segmentation.cpp
  sha256.cpp
)
target_include_directories(graspcue_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(graspcue_core
  PUBLIC Eigen3::Eigen
  PRIVATE graspcue_warnings opencv_core opencv_imgproc opencv_imgcodecs ZLIB::ZLIB)
