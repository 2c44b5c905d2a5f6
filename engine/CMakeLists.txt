# The engine is a handful of small libraries, one per folder, so that the CPU-only parts (graph,
# scene, reference) build and test without Vulkan. `stepmap_engine` bundles them all.

add_library(stepmap_core INTERFACE)
target_include_directories(stepmap_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/shaders/shared)
target_link_libraries(stepmap_core INTERFACE glm::glm stepmap_warnings)
target_compile_definitions(stepmap_core INTERFACE GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)

add_library(stepmap_engine INTERFACE)
target_link_libraries(stepmap_engine INTERFACE stepmap_core)

# Each folder defines stepmap_<folder> and adds it to stepmap_engine.
foreach(part graph scene reference gpu passes render)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
