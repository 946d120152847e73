# vision: steerable Gaussian-derivative primitives, compound features, matching and sampling.
add_library(graspcue_vision STATIC
  features.cpp
  filters.cpp
  planes.cpp
)
target_include_directories(graspcue_vision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(graspcue_vision
  PUBLIC graspcue_core nlohmann_json::nlohmann_json
  PRIVATE graspcue_warnings opencv_core opencv_imgproc TBB::tbb)
