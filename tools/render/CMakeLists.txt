add_executable(stepmap-render main.cpp options.cpp)
target_link_libraries(stepmap-render PRIVATE stepmap_engine stepmap_cli)
target_compile_definitions(stepmap-render PRIVATE STEPMAP_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
