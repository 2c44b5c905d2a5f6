# CPU-only tests of the frame graph core against a mock executor.
stepmap_add_test(graph_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/graph_test.cpp LABELS cpu quick)
