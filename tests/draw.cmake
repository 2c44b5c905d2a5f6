# Draw pass decisions that need no GPU (culling, the triangle order). CPU only.
stepmap_add_test(draw_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/draw_test.cpp LABELS cpu)
