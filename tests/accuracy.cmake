# Accuracy: the calibration mappings (CPU) and the stability tests against the committed
# path-traced references in tests/data/references (GPU, lavapipe; no Mitsuba, no Python).
stepmap_add_test(calibration_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/calibration_test.cpp LABELS cpu
                 LIBS nlohmann_json::nlohmann_json)
stepmap_add_test(reference_stability_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/reference_stability_test.cpp LABELS gpu accuracy
                 LIBS nlohmann_json::nlohmann_json)
# Records the errors the stability tests guard (tools/accuracy/record-stability.sh). Not a test.
add_executable(stability_record ${CMAKE_CURRENT_LIST_DIR}/stability_record.cpp)
target_link_libraries(stability_record PRIVATE stepmap_engine stepmap_test_support nlohmann_json::nlohmann_json)
