include(GoogleTest)

# Shared helpers for tests: where the assets are, validation-message counting.
add_library(stepmap_test_support INTERFACE)
target_include_directories(stepmap_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(stepmap_test_support INTERFACE STEPMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Each area registers its tests in tests/<area>.cmake with stepmap_add_test().
file(GLOB stepmap_test_areas CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(area ${stepmap_test_areas})
  include(${area})
endforeach()

# libFuzzer targets for the scene, glTF and .npy readers (clang only): see tests/fuzz/run.sh.
option(STEPMAP_FUZZ "Build libFuzzer targets (needs clang)" OFF)
if(STEPMAP_FUZZ)
  add_subdirectory(fuzz)
endif()
