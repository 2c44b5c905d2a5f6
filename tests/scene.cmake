# Scene: meshes, glTF loading, procedural shapes, the scene file, .npy output. CPU only.
# The test builds glTF files with nlohmann::json, so it links it directly.
stepmap_add_test(scene_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/scene_test.cpp LABELS cpu
                 LIBS nlohmann_json::nlohmann_json)
# The JSON outputs' number rule and writer (scene/json_output.h).
stepmap_add_test(json_output_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/json_output_test.cpp LABELS cpu quick)
