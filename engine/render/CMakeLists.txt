add_library(stepmap_render STATIC renderer.cpp light_list.cpp deform_frame.cpp density_warp.cpp image_io.cpp grid_dump.cpp scene_dump.cpp)
target_link_libraries(stepmap_render PUBLIC stepmap_passes stepmap_scene stepmap_reference PRIVATE PkgConfig::OIIO)
target_link_libraries(stepmap_engine INTERFACE stepmap_render)
