graspcue_add_test(test_mesh_loader SOURCES test_mesh_loader.cpp LIBS graspcue_mesh LABELS unit
                  TIMEOUT 120)
