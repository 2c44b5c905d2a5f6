add_library(stepmap_passes STATIC voxelize.cpp light.cpp propagate.cpp softmin.cpp multi.cpp radiance.cpp shade.cpp draw.cpp deform.cpp lit_mesh.cpp)
target_link_libraries(stepmap_passes PUBLIC stepmap_gpu PRIVATE meshoptimizer::meshoptimizer)
target_link_libraries(stepmap_engine INTERFACE stepmap_passes)
