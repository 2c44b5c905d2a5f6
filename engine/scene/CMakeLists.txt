# Scene: meshes (glTF loading, checking, welding, procedural shapes), materials and their density
# fields, the scene file, and .npy input and output. CPU only; no Vulkan.
add_library(stepmap_scene STATIC
  framing.cpp
  material_presets.cpp
  mesh.cpp
  animation.cpp
  procedural.cpp
  gltf.cpp
  gltf_animation.cpp
  gltf_files.cpp
  file_access.cpp
  atomic_write.cpp
  output_files.cpp
  density.cpp
  scene.cpp
  npy.cpp
  npy_read.cpp
  json_output.cpp
  surface_distance.cpp)
# Debian's libtinygltf.so already holds the tinygltf implementation, so no .cpp here defines
# TINYGLTF_IMPLEMENTATION; the header is only included.
# nlohmann_json is public: scene/json_output.h, which the dumps and stepmap-bench write with, takes its types.
target_link_libraries(stepmap_scene
  PUBLIC stepmap_core nlohmann_json::nlohmann_json
  PRIVATE stepmap_reference
  PRIVATE TinyGLTF::TinyGLTF)

target_link_libraries(stepmap_engine INTERFACE stepmap_scene)
