# --res auto and --budget-ms: the choice logic with given tables and timings, the scene kinds, the
# built-in table against docs/accuracy/auto_res.json (no GPU).
stepmap_add_test(auto_res_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/auto_res_test.cpp LABELS cpu LIBS nlohmann_json::nlohmann_json)
