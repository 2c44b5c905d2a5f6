# Beyond the paper (issue 6): point, spot and several lights; soft-min and per-light step maps.
stepmap_add_test(lights_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/lights_test.cpp LABELS gpu)
stepmap_add_test(variants_scene_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/variants_scene_test.cpp LABELS cpu quick)
stepmap_add_test(softmin_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/softmin_test.cpp LABELS gpu)
stepmap_add_test(multi_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/multi_test.cpp LABELS gpu)
stepmap_add_test(propagate_rgb_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/propagate_rgb_test.cpp LABELS gpu)
