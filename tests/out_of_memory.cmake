# Out of memory is an error, not a crash (issue 28): every allocation of creating and growing a
# renderer failed in turn by the fault hook (gpu/allocation.h).
stepmap_add_test(out_of_memory_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/out_of_memory_test.cpp LABELS gpu)
