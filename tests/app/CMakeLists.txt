graspcue_add_test(test_app_config SOURCES test_config.cpp test_records.cpp LIBS graspcue_app LABELS unit)
graspcue_add_test(test_app_cli SOURCES test_cli.cpp LIBS graspcue_core LABELS cli)
add_dependencies(test_app_cli graspcue)
graspcue_add_test(test_app_run_store SOURCES test_run_store.cpp LIBS graspcue_app LABELS unit)
graspcue_add_test(test_app_dataset_rle SOURCES test_dataset_rle.cpp LIBS graspcue_app LABELS unit)
graspcue_add_test(test_app_dataset SOURCES test_dataset.cpp
  LIBS graspcue_core nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs LABELS cli)
add_dependencies(test_app_dataset graspcue)
graspcue_add_test(test_app_experiment SOURCES test_experiment.cpp
  LIBS graspcue_core nlohmann_json::nlohmann_json LABELS cli TIMEOUT 900)
add_dependencies(test_app_experiment graspcue)
graspcue_add_test(test_app_reproduction SOURCES test_reproduction.cpp
  LIBS graspcue_core nlohmann_json::nlohmann_json LABELS slow TIMEOUT 3600)
add_dependencies(test_app_reproduction graspcue)
graspcue_add_test(test_app_disk SOURCES test_disk.cpp
  LIBS graspcue_core nlohmann_json::nlohmann_json LABELS cli TIMEOUT 600)
add_dependencies(test_app_disk graspcue)
graspcue_add_test(test_app_cluster SOURCES test_cluster.cpp
  LIBS graspcue_core nlohmann_json::nlohmann_json LABELS slow TIMEOUT 900)
add_dependencies(test_app_cluster graspcue)
graspcue_add_test(test_app_trial SOURCES trial/test_trial.cpp trial/test_score.cpp LIBS graspcue_trial
                  LABELS unit)
graspcue_add_test(test_app_event_loop SOURCES test_event_loop.cpp LIBS graspcue_app LABELS unit
  TIMEOUT 600)
graspcue_add_test(test_app_observation_cache SOURCES test_observation_cache.cpp LIBS graspcue_app
  LABELS unit)
graspcue_add_test(test_app_scene_plan SOURCES test_scene_plan.cpp LIBS graspcue_app LABELS unit)
graspcue_add_test(test_app_scene_placement SOURCES test_scene_placement.cpp LIBS graspcue_app
                  LABELS unit)
graspcue_add_test(test_app_dataset_bop_pose SOURCES test_dataset_bop_pose.cpp LIBS graspcue_app LABELS unit)
graspcue_add_test(test_app_dataset_bop SOURCES test_dataset_bop.cpp
  LIBS graspcue_core nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs LABELS cli)
add_dependencies(test_app_dataset_bop graspcue)
