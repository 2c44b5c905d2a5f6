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
endif()

# stepmap_add_test(name SOURCES a.cpp b.cpp [LABELS l1 l2]): one GoogleTest executable, registered with CTest.
function(stepmap_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE stepmap_engine stepmap_test_support GTest::gtest GTest::gtest_main ${T_LIBS})
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "STEPMAP_VALIDATION=1;STEPMAP_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    DISCOVERY_TIMEOUT 60)
endfunction()
