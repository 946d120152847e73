graspcue_add_test(test_learning_circular SOURCES test_circular.cpp LIBS graspcue_learning LABELS unit)
graspcue_add_test(test_learning_mixture SOURCES test_mixture.cpp LIBS graspcue_learning LABELS unit)
graspcue_add_test(test_learning_ks SOURCES test_ks.cpp LIBS graspcue_learning LABELS unit)
graspcue_add_test(test_learning_cli SOURCES test_cli.cpp LIBS nlohmann_json::nlohmann_json LABELS cli)
