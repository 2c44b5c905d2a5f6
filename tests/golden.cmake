stepmap_add_test(golden_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/golden_test.cpp LABELS gpu golden)
