# libFuzzer targets for the parsers of user files (issue 8, item 5). Configure a separate build
# with clang (scripts/fuzz.sh does):
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
#         -DGRASPCUE_FUZZ=ON -DGRASPCUE_BUILD_TESTS=OFF -DGRASPCUE_BUILD_BENCH=OFF
# Every target accepts graspcue::BadInput as its only failure mode; anything else is a crash.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRASPCUE_FUZZ=ON needs clang (-DCMAKE_CXX_COMPILER=clang++): libFuzzer")
endif()

# The code under test is instrumented for coverage and AddressSanitizer; the fuzz targets link
# the libFuzzer driver as well.
set(GRASPCUE_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer -g)
foreach(lib graspcue_core graspcue_mesh graspcue_physics graspcue_render graspcue_vision
            graspcue_learning graspcue_app)
  if(TARGET ${lib})
    target_compile_options(${lib} PRIVATE ${GRASPCUE_FUZZ_FLAGS})
  endif()
endforeach()

set(GRASPCUE_FUZZ_TARGETS)
function(graspcue_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}
                             ${PROJECT_BINARY_DIR}/app/generated)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address -fno-omit-frame-pointer -g)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(${name} PRIVATE graspcue_app graspcue_warnings ${ARGN})
  set(GRASPCUE_FUZZ_TARGETS ${GRASPCUE_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

graspcue_add_fuzzer(fuzz_config)
graspcue_add_fuzzer(fuzz_trials_csv)
graspcue_add_fuzzer(fuzz_mu0_json)
graspcue_add_fuzzer(fuzz_fit_mixture_csv)
graspcue_add_fuzzer(fuzz_ks_csv)
graspcue_add_fuzzer(fuzz_mesh_file)
graspcue_add_fuzzer(fuzz_mesh_soup)
add_custom_target(fuzzers DEPENDS ${GRASPCUE_FUZZ_TARGETS})
