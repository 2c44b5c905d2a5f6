add_executable(stepmap-render main.cpp options.cpp)
target_link_libraries(stepmap-render PRIVATE stepmap_engine stepmap_cli)
