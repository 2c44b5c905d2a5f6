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
  fluence.cpp
  thickness.cpp
  screen_space.cpp
)
# The fluence method's reference solves its diffusion system with Eigen's sparse conjugate gradient.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_link_libraries(stepmap_reference PUBLIC stepmap_core PRIVATE Eigen3::Eigen)
target_link_libraries(stepmap_engine INTERFACE stepmap_reference)
