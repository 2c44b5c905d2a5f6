add_library(stepmap_passes STATIC frame_resources.cpp pass_graph.cpp voxelize.cpp light.cpp propagate.cpp softmin.cpp fluence.cpp multi.cpp radiance.cpp shade.cpp draw.cpp readback.cpp deform.cpp lit_mesh.cpp draw_levels.cpp thickness.cpp screen_space.cpp)
target_link_libraries(stepmap_passes PUBLIC stepmap_gpu PRIVATE meshoptimizer::meshoptimizer stepmap_scene)
target_link_libraries(stepmap_engine INTERFACE stepmap_passes)
