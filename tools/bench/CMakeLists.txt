add_executable(stepmap-bench main.cpp options.cpp measure.cpp report.cpp)
target_link_libraries(stepmap-bench PRIVATE stepmap_engine stepmap_cli nlohmann_json::nlohmann_json)
# The Stanford meshes are looked up in the source tree's assets/ (also $STEPMAP_ASSETS).
