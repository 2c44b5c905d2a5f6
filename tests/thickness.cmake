# The thickness technique's CPU reference (engine/reference/thickness.h): the slab's transmittance and
# reflectance, a box's light depth map and shading. CPU only.
stepmap_add_test(thickness_reference_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/thickness_reference_test.cpp LABELS cpu quick)
# The GPU passes (lightdepth, thickness) against that reference on lavapipe: the maps texel for
# texel, the vertex radiance; colour, several lights, a point light, a deforming mesh; no voxel pass.
stepmap_add_test(thickness_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/thickness_test.cpp LABELS gpu quick)
# The screen-space technique: its kernel (CPU) and its blur on lavapipe against reference::screenSpaceBlur.
stepmap_add_test(screen_space_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/screen_space_test.cpp LABELS gpu quick)
