# Warnings live in one INTERFACE target that every stepmap target links.
add_library(stepmap_warnings INTERFACE)
target_compile_options(stepmap_warnings INTERFACE -Wall -Wextra -Wshadow
  # Vulkan structs are initialised as `VkFooInfo info{VK_STRUCTURE_TYPE_FOO_INFO};` (the rest zero).
  -Wno-missing-field-initializers)
if(STEPMAP_WERROR)
  target_compile_options(stepmap_warnings INTERFACE -Werror)
endif()
# The CPU reference must round exactly like the shaders (which use `precise`): no FMA contraction.
target_compile_options(stepmap_warnings INTERFACE -ffp-contract=off)

if(STEPMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12's flow analysis under the sanitizers reports false 'maybe uninitialized' warnings inside
  # libstdc++ (std::regex, std::function); they are not in our code.
  add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=address,undefined)
  # The Vulkan loader dlclose()s Mesa's lavapipe driver before LeakSanitizer runs at exit, which
  # leaves its allocations as "<unknown module>". Preloading it into the test programs keeps it
  # mapped, so every leak report names its module and scripts/lsan.supp can suppress exactly
  # lavapipe's own (see the reasons there). Only the driver: it exports nothing but its vk_icd*
  # entry points, whereas the validation layer exports vkGetInstanceProcAddr & co., which a preload
  # would interpose over the loader's (and synchronization validation then reports nothing). The
  # ASan runtime must come first in the list. Script tests (Python) get the list as
  # $STEPMAP_TEST_PRELOAD and pass it on to the programs they start, not to the interpreter.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE _asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_library(STEPMAP_LAVAPIPE_LIB vulkan_lvp)
  set(_preload "${_asan_runtime}")
  if(STEPMAP_LAVAPIPE_LIB)
    string(APPEND _preload ":${STEPMAP_LAVAPIPE_LIB}")
  endif()
  set(STEPMAP_TEST_PRELOAD "${_preload}")
endif()

# Environment of the script tests (Python): validation on, and under the sanitizers the preload
# list above for the programs they start.
set(STEPMAP_SCRIPT_TEST_ENV "STEPMAP_VALIDATION=1")
if(STEPMAP_TEST_PRELOAD)
  list(APPEND STEPMAP_SCRIPT_TEST_ENV "STEPMAP_TEST_PRELOAD=${STEPMAP_TEST_PRELOAD}")
endif()

# stepmap_add_pytest(name FILE tests/x_test.py [ARGS ...] [LABELS l1 l2] [TIMEOUT s]
#                    [ENVIRONMENT VAR=value ...] [SKIP_REGULAR_EXPRESSION re]):
# one file of end-to-end tests run by pytest (`python3 -m pytest -q FILE ARGS`) from the source
# root, with the script tests' environment (STEPMAP_SCRIPT_TEST_ENV) unless ENVIRONMENT is given.
# ARGS name the programs under test (--render $<TARGET_FILE:stepmap-render>, ...) and may select
# tests (-m window).
function(stepmap_add_pytest name)
  cmake_parse_arguments(T "" "FILE;TIMEOUT;SKIP_REGULAR_EXPRESSION" "ARGS;LABELS;ENVIRONMENT" ${ARGN})
  if(NOT T_ENVIRONMENT)
    set(T_ENVIRONMENT ${STEPMAP_SCRIPT_TEST_ENV})
  endif()
  # -B: no __pycache__ written into the source tree.
  add_test(NAME ${name} COMMAND ${Python3_EXECUTABLE} -B -m pytest -q ${T_FILE} ${T_ARGS} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "${T_ENVIRONMENT}")
  if(T_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
  endif()
  if(T_SKIP_REGULAR_EXPRESSION)
    set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "${T_SKIP_REGULAR_EXPRESSION}")
  endif()
endfunction()

# stepmap_add_test(name SOURCES a.cpp b.cpp [LABELS l1 l2]): one GoogleTest executable, registered with CTest.
function(stepmap_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE stepmap_engine stepmap_test_support GTest::gtest GTest::gtest_main ${T_LIBS})
  # gtest_discover_tests splits a list-valued ENVIRONMENT into separate properties, so a test gets
  # one variable that way; the sanitizer preload goes in through the test launcher instead.
  if(STEPMAP_TEST_PRELOAD)
    set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR "env;LD_PRELOAD=${STEPMAP_TEST_PRELOAD}")
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    PROPERTIES ENVIRONMENT "STEPMAP_VALIDATION=1"
    TEST_LIST ${name}_TESTS
    DISCOVERY_TIMEOUT 60)
  # The labels go on in a script CTest reads after the discovered tests: gtest_discover_tests's
  # PROPERTIES is a flat key-value list, so a list of labels passed there would be split, its second
  # label taken for a property name (and ENVIRONMENT after it lost).
  if(T_LABELS)
    set(labels_script "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
    file(WRITE "${labels_script}"
         "if(DEFINED ${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_script}")
  endif()
endfunction()
