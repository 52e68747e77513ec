#pragma once
// Exports of a recorded run: CSV (one file per table, optionally one samples file per parameter) and the
// ARINC-429 words as text. Offline tools: errors throw RecordError.
#include <cstddef>
#include <functional>
#include <string>

#include "bridge/engine/observer.hpp"

namespace hilgate::record {

class Database;

// Every raw frame of a record in capture order (schema 3 frame_blocks; a schema 2 record's frames rows;
// none in older records). Returns the count; a malformed block throws RecordError naming it.
std::size_t for_each_recorded_frame(Database& db, const std::function<void(const engine::FrameRecord&)>& f);

// Writes DIR/<table>.csv for every table of the schema, the raw frames as DIR/frames.csv (one row per frame,
// data in hex), and DIR/samples/<parameter>.csv when `per_parameter`. Returns the number of files written.
std::size_t export_csv(Database& db, const std::string& dir, bool per_parameter);

// The ARINC-429 words as text, in arrival order. From the raw frames when the record has them (every word in
// and out): `t_capture_s bus dir label sdi ssm word`; from the samples otherwise (older records, and runs
// whose ports do not report frames): `t_capture_s bus label sdi ssm word parameter`. Returns the word count.
std::size_t export_a429(Database& db, const std::string& path);

// The recorded CAN frames in the can-utils log format (`candump -l`, `canplayer -I`): `(sec.usec) IFACE
// ID#DATA`, `##<flags>` for CAN FD; IFACE is the bus's kernel interface name when it has one, else the bus
// name. `direction` is "in", "out" or "both". Returns the number of frames.
std::size_t export_candump(Database& db, const std::string& path, const std::string& direction = "both");

std::string csv_field(const std::string& text);  // quoted when it holds a comma, quote or line break

}  // namespace hilgate::record
