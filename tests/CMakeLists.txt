# Tests mirror the source tree: tests/<module>/ tests <module>/.
# Labels: "unit" (fast, run under ASan in CI), "cli" (runs the binary), "slow" (opt-in experiments).
include(GoogleTest)

# graspcue_add_test(NAME SOURCES a.cpp b.cpp LIBS graspcue_x ... [LABELS unit ...] [TIMEOUT s])
function(graspcue_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} graspcue_warnings GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})  # tests/support/
  target_compile_definitions(${name} PRIVATE
    GRASPCUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GRASPCUE_BINARY="$<TARGET_FILE:graspcue>")
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
                       DISCOVERY_TIMEOUT 60)
endfunction()

foreach(dir core mesh physics render vision learning app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
