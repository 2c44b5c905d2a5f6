# Density fields: the .npy volume reader, the shell's distance to the surface, the npy and shell
# kinds of the scene file, and the rest-pose lookup of deforming meshes. CPU only.
stepmap_add_test(density_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/density_test.cpp LABELS cpu quick)
