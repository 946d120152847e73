graspcue_add_test(test_core SOURCES test_rng.cpp test_angles.cpp test_atomic_file.cpp test_sha256.cpp
                  test_object.cpp test_polygon.cpp test_image.cpp
                  test_options.cpp test_segmentation.cpp LIBS graspcue_core LABELS unit)
