graspcue_add_test(test_app_config SOURCES test_config.cpp LIBS graspcue_app LABELS unit)
graspcue_add_test(test_app_cli SOURCES test_cli.cpp LIBS graspcue_core LABELS cli)
add_dependencies(test_app_cli graspcue)
