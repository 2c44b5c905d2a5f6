# Draw pass decisions that need no GPU (culling, the triangle order). CPU only.
stepmap_add_test(draw_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/draw_test.cpp LABELS cpu quick)
# The draw's simplified levels and the choice among them (passes/draw_levels.h). CPU only; the GPU
# draw with them is checked by gpu_stages_tests' DrawLevels cases and the programs' tests.
stepmap_add_test(draw_levels_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/draw_levels_test.cpp LABELS cpu quick)
