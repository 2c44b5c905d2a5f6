# The simplified copy of a fine mesh that voxelize and light may read (passes/lit_mesh.h). CPU only;
# the GPU passes on it against the CPU reference are gpu_stages_tests' LitMesh cases.
stepmap_add_test(lit_mesh_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/lit_mesh_test.cpp LABELS cpu quick)
