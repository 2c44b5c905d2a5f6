# Faults during a frame (a wait that times out) become errors, not hangs.
stepmap_add_test(faults_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/faults_test.cpp LABELS gpu)
