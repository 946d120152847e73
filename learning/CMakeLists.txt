# learning: circular statistics, von Mises mixtures (NLopt), KSD thresholds, the instance-based
# learner of paper section 4. Plain data in and out; NLopt and TBB stay private.
add_library(graspcue_learning STATIC
  circular.cpp
  configuration.cpp
  ks.cpp
  learner.cpp
  mixture.cpp
)
target_include_directories(graspcue_learning PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(graspcue_learning
  PUBLIC graspcue_core nlohmann_json::nlohmann_json
  PRIVATE graspcue_warnings NLopt::nlopt TBB::tbb)
