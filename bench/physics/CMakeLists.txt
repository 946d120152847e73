graspcue_add_bench(bench_physics_mu0 SOURCES bench_mu0.cpp LIBS graspcue_physics)
# Grasp trial and raw Bullet stepping (docs/performance.md, physics section).
graspcue_add_bench(bench_physics SOURCES bench_physics.cpp LIBS graspcue_physics)
