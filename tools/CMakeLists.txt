# Value parsing shared by the tools and the viewer (tools/common/cli.h).
add_library(stepmap_cli INTERFACE)
target_include_directories(stepmap_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)

foreach(tool render bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
