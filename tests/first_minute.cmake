# The first minute: --mesh framing of the Stanford models and CesiumMan, the material presets and
# their unit conversion, exposure and tone mapping, the default scene with auto exposure for every
# method (lavapipe).
stepmap_add_test(first_minute_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/first_minute_test.cpp LABELS gpu quick)
