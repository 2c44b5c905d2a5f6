# The light pass's triangle order (passes/light.h lightTriangleOrder). CPU only.
stepmap_add_test(light_order_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/light_order_test.cpp LABELS cpu)
