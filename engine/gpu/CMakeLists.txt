add_library(stepmap_gpu STATIC allocation.cpp context.cpp resources.cpp pipeline.cpp graph_vulkan.cpp live_objects.cpp)
target_link_libraries(stepmap_gpu PUBLIC stepmap_core stepmap_graph Vulkan::Vulkan PRIVATE stepmap_shaders)
target_link_libraries(stepmap_engine INTERFACE stepmap_gpu)
