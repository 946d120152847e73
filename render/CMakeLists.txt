# render: overhead camera images (Embree 3 path tracer + sensor model). Embree is used only here, in
# embree_scene.cpp, and linked PRIVATE.
add_library(graspcue_render STATIC
  embree_scene.cpp
  linear_cache.cpp
  renderer.cpp
  sensor.cpp
  table_texture.cpp
)
target_include_directories(graspcue_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(graspcue_render
  PUBLIC graspcue_core
  PRIVATE graspcue_warnings embree TBB::tbb)
