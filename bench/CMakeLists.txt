# Google Benchmark programs, one per module: bench_<module>. Numbers go in docs/performance.md.
function(graspcue_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} graspcue_warnings benchmark::benchmark
                        benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE GRASPCUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

foreach(f mesh physics render vision learning app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${f}/CMakeLists.txt)
    add_subdirectory(${f})
  endif()
endforeach()
