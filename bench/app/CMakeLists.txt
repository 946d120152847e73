graspcue_add_bench(bench_app_trial SOURCES bench_trial.cpp LIBS graspcue_app)
