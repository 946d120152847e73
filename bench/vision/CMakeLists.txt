graspcue_add_bench(bench_vision SOURCES bench_vision.cpp
                   LIBS graspcue_vision opencv_core opencv_imgproc TBB::tbb)
