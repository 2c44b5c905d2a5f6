# The fluence method's CPU reference (engine/reference/fluence.h): power balance, the slab and the
# sphere against their analytic diffusion solutions, positivity, the Robin boundary, the self-shadow
# march and the source's independence of the tessellation. CPU only.
stepmap_add_test(fluence_reference_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/fluence_reference_test.cpp LABELS cpu quick)
# The GPU passes against that reference, the solve's convergence, warm start and cap (lavapipe).
stepmap_add_test(fluence_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/fluence_test.cpp LABELS gpu quick)
# The near-surface terms of the CPU reference: the unscattered share's power and slab limit, the
# marched single scattering against the half-space's closed form, the directional exit. CPU only.
stepmap_add_test(fluence_near_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/fluence_near_test.cpp LABELS cpu quick)
