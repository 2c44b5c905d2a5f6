# Hostile glTF and scene files, and outputs that are all or nothing (issue 31): tests/hostile_test.py
# makes the files at test time (tests/hostile_files.py) in a temporary folder.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME hostile_files COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/hostile_test.py $<TARGET_FILE:stepmap-render>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(hostile_files PROPERTIES LABELS "gpu;cli;quick" ENVIRONMENT "${STEPMAP_SCRIPT_TEST_ENV}" TIMEOUT 300)
