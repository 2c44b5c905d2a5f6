# The --res auto table (docs/accuracy/auto_res.json, written by tools/accuracy/auto_res_table.py from
# the accuracy results), compiled in; editing the file re-runs the configure step.
set(stepmap_auto_res_json ${PROJECT_SOURCE_DIR}/docs/accuracy/auto_res.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${stepmap_auto_res_json})
file(READ ${stepmap_auto_res_json} STEPMAP_AUTO_RES_JSON)
configure_file(auto_res_table.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/auto_res_table.cpp @ONLY)

add_library(stepmap_render STATIC renderer.cpp renderer_graph.cpp alternate_frames.cpp renderer_cpu.cpp light_list.cpp deform_frame.cpp
            density_warp.cpp image_io.cpp image_look.cpp grid_dump.cpp scene_dump.cpp auto_res.cpp ${CMAKE_CURRENT_BINARY_DIR}/auto_res_table.cpp)
target_link_libraries(stepmap_render PUBLIC stepmap_passes stepmap_scene stepmap_reference Threads::Threads
                      PRIVATE PkgConfig::OIIO nlohmann_json::nlohmann_json)
target_link_libraries(stepmap_engine INTERFACE stepmap_render)
