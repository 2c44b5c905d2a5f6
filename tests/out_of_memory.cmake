# Out of memory is an error, not a crash (issue 28): every allocation of creating and growing a
# renderer failed in turn by the fault hook (gpu/allocation.h).
stepmap_add_test(out_of_memory_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/out_of_memory_test.cpp LABELS gpu)
# What the three programs make of one failed allocation ($STEPMAP_FAULT_OOM): the tools exit 1 with
# one line and no output, the viewer keeps the scene it had when a change cannot be made.
if(TARGET stepmap-viewer AND TARGET stepmap-render AND TARGET stepmap-bench)
  stepmap_add_pytest(out_of_memory FILE tests/out_of_memory_test.py
                     ARGS --render $<TARGET_FILE:stepmap-render> --bench $<TARGET_FILE:stepmap-bench>
                          --viewer $<TARGET_FILE:stepmap-viewer>
                     LABELS gpu cli viewer TIMEOUT 300)
endif()
