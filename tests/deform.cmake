# Deformation: the deformers' arithmetic, animation sampling, glTF skins and morph targets, the grid
# that follows the object, scene keys (CPU only); the deform pass against its CPU reference and
# whole animated frames on the GPU; temporal stability (flicker) of deforming and rotating meshes.
stepmap_add_test(deform_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/deform_test.cpp LABELS cpu quick)
stepmap_add_test(deform_gpu_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/deform_gpu_test.cpp LABELS gpu)
stepmap_add_test(stability_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/stability_test.cpp LABELS gpu)
