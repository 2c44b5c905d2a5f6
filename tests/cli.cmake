find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME cli_render COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/cli_test.py $<TARGET_FILE:stepmap-render>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_render PROPERTIES LABELS "gpu;cli" ENVIRONMENT "${STEPMAP_SCRIPT_TEST_ENV}" TIMEOUT 600)
