# The engine's counts of live Vulkan objects and device memory (gpu/live_objects.h), as the soak
# test reads them.
stepmap_add_test(live_objects_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/live_objects_test.cpp LABELS gpu quick)
