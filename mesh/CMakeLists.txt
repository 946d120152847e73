# mesh: the one module that parses untrusted 3D files (assimp, linked PRIVATE). assimp runs in a
# resource-limited child process; the parent validates the triangle soup (mesh_loader.h).
add_library(graspcue_mesh STATIC
  import_child.cpp
  mesh_loader.cpp
  mesh_properties.cpp
)
target_include_directories(graspcue_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(graspcue_mesh
  PUBLIC graspcue_core
  PRIVATE graspcue_warnings assimp::assimp)
