# Synchronization validation reports a hazard recorded on purpose (its own program: see the test).
stepmap_add_test(sync_validation_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/sync_validation_test.cpp LABELS gpu)
