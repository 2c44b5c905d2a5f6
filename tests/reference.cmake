# CPU reference algorithms (engine/reference): voxelization, light, medium, step map, shading.
stepmap_add_test(reference_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/reference_test.cpp LABELS cpu quick)
stepmap_add_test(reference_open_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/reference_open_test.cpp LABELS cpu quick)
