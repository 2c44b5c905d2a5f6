# GPU stage vs CPU reference on whatever Vulkan device there is (lavapipe on CI), validation on.
stepmap_add_test(gpu_stages_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/gpu_stages_test.cpp LABELS gpu quick)
