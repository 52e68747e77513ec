#pragma once
// Exports of a recorded run: CSV (one file per table, optionally one samples file per parameter) and the
// ARINC-429 words as text. Offline tools: errors throw RecordError.
#include <cstddef>
#include <string>

namespace hilgate::record {

class Database;

// Writes DIR/<table>.csv for every table of the schema (and DIR/samples/<parameter>.csv when
// `per_parameter`). Returns the number of files written.
std::size_t export_csv(Database& db, const std::string& dir, bool per_parameter);

// One line per received ARINC-429 word of every parameter read from an a429 bus, in arrival order:
// `t_capture_s bus label sdi ssm word parameter`. Returns the number of words.
std::size_t export_a429(Database& db, const std::string& path);

std::string csv_field(const std::string& text);  // quoted when it holds a comma, quote or line break

}  // namespace hilgate::record
