# physics: Bullet simulation, the grasp controller and grasp quality mu0. Bullet is linked PRIVATE
# and no header of this module includes it.
add_library(graspcue_physics STATIC
  mu0.cpp
  grasp.cpp
  hand_sim.cpp
  object_surface.cpp
  sim_health.cpp
  convex_hull.cpp
  oracle.cpp
)
target_include_directories(graspcue_physics PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(graspcue_physics SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(graspcue_physics
  PUBLIC graspcue_core
  PRIVATE graspcue_warnings ${BULLET_LIBRARIES})
