# vision: steerable Gaussian-derivative primitives, compound features, matching and sampling.
add_library(graspcue_vision STATIC
  features.cpp
  filters.cpp
  planes.cpp
)
target_include_directories(graspcue_vision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(graspcue_vision
  PUBLIC graspcue_core nlohmann_json::nlohmann_json
  PRIVATE graspcue_warnings TBB::tbb)
# planes.cpp compiles its hot loops for AVX-512, AVX2 and baseline x86-64 (target_clones). GCC
# contracts a * b + c into FMA by default in C++ (even with -std=c++17), and only where the target
# has FMA, which would make the basis differ in the last bits between CPUs: keep every version to
# separately rounded multiplies and adds so that a run gives the same bits on any x86-64 machine.
# -fno-math-errno lets the square roots vectorise (nothing reads errno).
# tests/vision builds single-ISA copies of planes.cpp with the same options.
set(GRASPCUE_VISION_PLANES_OPTIONS -ffp-contract=off -fno-math-errno CACHE INTERNAL
    "compile options of vision/planes.cpp")
set_source_files_properties(planes.cpp PROPERTIES COMPILE_OPTIONS
                            "${GRASPCUE_VISION_PLANES_OPTIONS}")
