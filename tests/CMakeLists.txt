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

# Source checks: the include arrows of docs/dependencies.txt, and no citation of the design notes
# kept outside the repository. Each check also has a self-test that plants violations in a scratch
# tree, so a checker that reports nothing cannot pass.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(check check_includes check_citations)
  add_test(NAME ${check}
           COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/${check}.py
                   --root ${PROJECT_SOURCE_DIR})
  add_test(NAME ${check}_self_test
           COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/${check}.py --self-test)
  set_tests_properties(${check} ${check}_self_test PROPERTIES LABELS unit TIMEOUT 60)
endforeach()
# The seed aggregation of scripts/reproduce.sh: bootstrap intervals against known answers.
add_test(NAME aggregate_self_test
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/aggregate.py --self-test)
set_tests_properties(aggregate_self_test PROPERTIES LABELS unit TIMEOUT 60)
# The configuration records of a run's models (scripts/records.py): a world of known records.
add_test(NAME records_self_test
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/records.py --self-test)
set_tests_properties(records_self_test PROPERTIES LABELS unit TIMEOUT 60)
