# stepmap-bench end to end: JSON/CSV fields, --deform, bad input (never timings).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME bench_cli COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/bench_test.py $<TARGET_FILE:stepmap-bench>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(bench_cli PROPERTIES LABELS "gpu;cli" ENVIRONMENT "${STEPMAP_SCRIPT_TEST_ENV}" TIMEOUT 600)
