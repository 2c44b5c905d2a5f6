# The command-line layer the three programs share (tools/common: CLI11, the shared options, the
# value parsers of cli.h).
add_library(stepmap_cli STATIC common/command_line.cpp common/assets.cpp)
target_include_directories(stepmap_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(stepmap_cli PUBLIC stepmap_engine CLI11::CLI11)
target_compile_definitions(stepmap_cli PRIVATE STEPMAP_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")

foreach(tool render bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
