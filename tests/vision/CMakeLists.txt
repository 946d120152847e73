graspcue_add_test(test_vision_filters SOURCES test_filters.cpp
                  LIBS graspcue_vision opencv_core opencv_imgproc LABELS unit)
graspcue_add_test(test_vision_orientation SOURCES test_orientation.cpp
                  LIBS graspcue_vision opencv_core opencv_imgproc LABELS unit)
graspcue_add_test(test_vision_features SOURCES test_features.cpp
                  LIBS graspcue_vision TBB::tbb LABELS unit)
