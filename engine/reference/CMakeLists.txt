# CPU reference versions of every GPU stage (reference.h). No Vulkan: builds and tests anywhere.
add_library(stepmap_reference STATIC
  voxelize.cpp
  light.cpp
  medium.cpp
  propagate.cpp
  softmin.cpp
  multi.cpp
  shade.cpp
  deform.cpp
)
target_link_libraries(stepmap_reference PUBLIC stepmap_core)
target_link_libraries(stepmap_engine INTERFACE stepmap_reference)
