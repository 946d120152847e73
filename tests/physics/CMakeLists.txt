graspcue_add_test(test_physics_mu0 SOURCES test_mu0.cpp LIBS graspcue_physics LABELS unit)
graspcue_add_test(test_physics_mu0_cli SOURCES test_mu0_cli.cpp LIBS nlohmann_json::nlohmann_json
                  LABELS cli)
add_dependencies(test_physics_mu0_cli graspcue)
# Grasp controller and scene (Bullet): the core grasp tests run in the default suite.
graspcue_add_test(test_physics_grasp SOURCES test_grasp.cpp LIBS graspcue_physics LABELS unit
                  TIMEOUT 600)
graspcue_add_test(test_physics_settle SOURCES test_settle.cpp LIBS graspcue_physics LABELS unit)
graspcue_add_test(test_physics_sim_health SOURCES test_sim_health.cpp LIBS graspcue_physics
                  LABELS unit)
graspcue_add_test(test_physics_grasp_health SOURCES test_grasp_health.cpp LIBS graspcue_physics
                  LABELS unit)
graspcue_add_test(test_physics_object_surface SOURCES test_object_surface.cpp LIBS graspcue_physics
                  LABELS unit)
graspcue_add_test(test_physics_grasp_cli SOURCES test_grasp_cli.cpp
                  LIBS nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(test_physics_grasp_cli graspcue)
graspcue_add_test(test_physics_grasp_stats SOURCES test_grasp_stats.cpp LIBS graspcue_physics
                  LABELS slow TIMEOUT 900)
graspcue_add_test(test_physics_convex_decomposition SOURCES test_convex_decomposition.cpp
                  LIBS graspcue_physics LABELS unit)
graspcue_add_test(test_physics_grasp_options SOURCES test_grasp_options.cpp LIBS graspcue_physics
                  LABELS unit)
graspcue_add_test(test_physics_oracle SOURCES test_oracle.cpp LIBS graspcue_physics LABELS unit)
graspcue_add_test(test_physics_hand_sim SOURCES test_hand_sim.cpp LIBS graspcue_physics
                  LABELS unit)
