// stepmap-bench's outputs: the three tables on stdout, the JSON rows and the CSV.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "measure.h"

namespace stepmap::bench {

// The full-frame table, the table of static, camera-only and light-only frames, and the table of
// propagate against Dijkstra.
void printTables(const std::vector<Row>& rows, const Settings& set);

// One row as the JSON list's object (docs/benchmarks.md names the fields).
nlohmann::json toJson(const Row& row);

// The rows as CSV, a header line and one line per row.
std::string toCsv(const std::vector<Row>& rows);

} // namespace stepmap::bench
