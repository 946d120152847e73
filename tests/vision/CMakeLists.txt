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

# vision/planes.cpp built for one instruction set each (no load-time clones), run by
# test_vision_isa_identity to check that every version gives the same bits.
set(GRASPCUE_ISA_FLAGS_baseline "")
set(GRASPCUE_ISA_FLAGS_avx2 -mavx2 -mfma)
set(GRASPCUE_ISA_FLAGS_avx512 -mavx512f -mavx2 -mfma)
foreach(isa baseline avx2 avx512)
  add_executable(vision_isa_probe_${isa} isa_probe.cpp ${PROJECT_SOURCE_DIR}/vision/planes.cpp
                 ${PROJECT_SOURCE_DIR}/vision/filters.cpp)
  target_compile_definitions(vision_isa_probe_${isa} PRIVATE GRASPCUE_VISION_NO_CLONES)
  target_compile_options(vision_isa_probe_${isa} PRIVATE ${GRASPCUE_VISION_PLANES_OPTIONS}
                         ${GRASPCUE_ISA_FLAGS_${isa}})
  target_include_directories(vision_isa_probe_${isa} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(vision_isa_probe_${isa} PRIVATE graspcue_core nlohmann_json::nlohmann_json
                        graspcue_warnings)
endforeach()
graspcue_add_test(test_vision_isa_identity SOURCES test_isa_identity.cpp
                  LIBS graspcue_vision LABELS unit)
target_compile_definitions(test_vision_isa_identity PRIVATE
  GRASPCUE_PROBE_BASELINE="$<TARGET_FILE:vision_isa_probe_baseline>"
  GRASPCUE_PROBE_AVX2="$<TARGET_FILE:vision_isa_probe_avx2>"
  GRASPCUE_PROBE_AVX512="$<TARGET_FILE:vision_isa_probe_avx512>")
add_dependencies(test_vision_isa_identity vision_isa_probe_baseline vision_isa_probe_avx2
                 vision_isa_probe_avx512)
graspcue_add_test(test_vision_options SOURCES test_vision_options.cpp LIBS graspcue_vision
                  LABELS unit)
