graspcue_add_bench(bench_app_trial SOURCES bench_trial.cpp LIBS graspcue_app)
graspcue_add_bench(bench_app_long_run SOURCES bench_long_run.cpp LIBS graspcue_app)
# Not a Google benchmark: the centring-accuracy table of docs/physics.md.
add_executable(centring_accuracy centring_accuracy.cpp)
target_link_libraries(centring_accuracy PRIVATE graspcue_trial graspcue_warnings)
