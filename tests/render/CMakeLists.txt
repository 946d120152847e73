graspcue_add_test(test_render_geometry SOURCES test_render_geometry.cpp LIBS graspcue_render LABELS unit)
graspcue_add_test(test_render_determinism SOURCES test_render_determinism.cpp LIBS graspcue_render LABELS unit)
graspcue_add_test(test_render_noise SOURCES test_render_noise.cpp LIBS graspcue_render LABELS unit)
graspcue_add_test(test_render_realism SOURCES test_render_realism.cpp LIBS graspcue_render LABELS unit)
graspcue_add_test(test_render_centroid SOURCES test_render_centroid.cpp LIBS graspcue_render LABELS unit)
graspcue_add_test(test_render_cli SOURCES test_render_cli.cpp
                  LIBS graspcue_core nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(test_render_cli graspcue)
graspcue_add_test(test_render_options SOURCES test_render_options.cpp LIBS graspcue_render LABELS unit)
graspcue_add_test(test_linear_cache SOURCES test_linear_cache.cpp LIBS graspcue_render LABELS unit)
graspcue_add_test(test_render_camera_pose SOURCES test_render_camera_pose.cpp LIBS graspcue_render LABELS unit)
graspcue_add_test(test_render_multi_object SOURCES test_render_multi_object.cpp
                  LIBS graspcue_render graspcue_app LABELS unit)
graspcue_add_test(test_embree_scene SOURCES test_embree_scene.cpp LIBS graspcue_render LABELS unit)
