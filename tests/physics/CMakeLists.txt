graspcue_add_test(test_physics_mu0 SOURCES test_mu0.cpp LIBS graspcue_physics LABELS unit)
graspcue_add_test(test_physics_mu0_cli SOURCES test_mu0_cli.cpp LIBS nlohmann_json::nlohmann_json
                  LABELS cli)
add_dependencies(test_physics_mu0_cli graspcue)
