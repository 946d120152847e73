graspcue_add_test(test_vision_filters SOURCES test_filters.cpp
                  LIBS graspcue_vision opencv_core opencv_imgproc LABELS unit)
graspcue_add_test(test_vision_orientation SOURCES test_orientation.cpp
                  LIBS graspcue_vision opencv_core opencv_imgproc LABELS unit)
graspcue_add_test(test_vision_features SOURCES test_features.cpp
                  LIBS graspcue_vision TBB::tbb LABELS unit)
graspcue_add_test(test_vision_cli SOURCES test_cli.cpp LIBS graspcue_vision LABELS cli)
add_dependencies(test_vision_cli graspcue)

# Not a test: writes the figures of docs/features.md (vision_make_figures docs/images).
add_executable(vision_make_figures make_figures.cpp)
target_link_libraries(vision_make_figures PRIVATE graspcue_vision opencv_core opencv_imgproc graspcue_warnings)
