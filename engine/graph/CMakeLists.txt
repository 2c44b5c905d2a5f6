# The frame graph core: pure C++, no Vulkan types, so it builds and is tested on any machine.
add_library(stepmap_graph STATIC framegraph.cpp)
target_link_libraries(stepmap_graph PUBLIC stepmap_core)
target_link_libraries(stepmap_engine INTERFACE stepmap_graph)
