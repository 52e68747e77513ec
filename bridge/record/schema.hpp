#pragma once
// The RUN.db schema (SQLite, WAL). One file per run; `hilgate report` and `hilgate export` read it, and any
// sqlite3 client can. Times: t_s columns are run (simulation) seconds, *_ns columns are UTC nanoseconds.
// Values are SI with angles in degrees; `parameters.unit` names the unit. Enumerations are stored as text in
// the small tables and as integers in `samples` (health 0 ok, 1 suspect, 2 failed; publish_status 0 normal, 1
// ncd, 2 failure_warning, 3 test; reasons is the bit set of validate::Reason: 1 residual, 2 status, 4
// failure, 8 parity, 16 stale, 32 frozen, 64 no reference, 128 stimulus).
//
//   meta(key, value)              schema_version, hilgate_version, bench, seed, config_path, started_utc_ns,
//                                 finished_utc_ns, end_s, interrupted (0/1), complete (0/1: finish() ran),
//                                 verdict (PASS/FAIL), summary_text
//   config(path, text)            the configuration used, as TOML (includes merged)
//   parameters(idx, name, model, sensor, unit, circular, source_bus, source_kind, source_label,
//              gate_sigma, confirm_s, recover_s)
//   samples(parameter, t_capture_s, t_publish_ns, raw, measured, expected, sigma, residual, ratio, health,
//           reasons, published, publish_status, substituted, silent, t_decided_s)   one row per measurement,
//           parameter = idx; substituted: 0 no, 1 by the reference model, 2 by a [[fusion]] of the other
//           sensors; silent 1: no measurement - the row is what went out on the model tick while the
//           source was silent (a held value flagged NCD, or a substitute), raw 0 and measured / residual /
//           ratio NULL; t_decided_s: the model time (last tick) of the decision, after t_capture_s for a
//           value polled before a tick and handed over after it (replay steps to it)
//   health(parameter, t_s, from_health, to_health, reasons)    every health transition
//   faults(name, target, active, t_s)                          every fault window start (1) and end (0)
//   fault_windows(name, target, type, start_s, end_s)          the campaign (end_s NULL: never ends)
//   outcomes(name, target, type, parameter, start_s, end_s, detected_s, recovered_s, reasons)
//   false_alarms(parameter, t_s, reasons)
//   counters(scope, name, value)  scope: recorder, engine, bus:<name>, parameter:<name>
//   buses(idx, name, kind, interface)                          the configuration's buses
//   frame_blocks(first_t_s, last_t_s, count, records)   every raw frame in and out, packed by writer batch
//                                 (frame_block.hpp has the layout; `hilgate export --csv` writes frames.csv with
//                                 one row per frame): bus = buses.idx; kind 0 ARINC-429 word (id = label, data =
//                                 the 32-bit word little-endian, flags = converter channel), 1 CAN frame (id with
//                                 bit 31 set = extended, flags bit 0 FD, 1 BRS, 2 remote, 3 error frame);
//                                 direction 0 in, 1 out
//   stimulus(t_s, device, quantity, kind, commanded, actual, settle, text)   what each [[stimulus]] did:
//                                 kind readback (commanded / actual in SI, settle: settled, moving, not
//                                 settling), state (text: connecting / running / FAILED / safe and why),
//                                 command, reply or error (text: the line); quantity only on readbacks
//
// The recorder's own counters (scope 'recorder'): samples_queued, samples_written, samples_dropped (queue
// full), events_dropped, frames_queued, frames_written, frames_dropped, batches, max_queue_fill,
// write_errors, writer_promotions (a queue passed half full: the SCHED_IDLE writer went back to normal
// priority), samples_unwritten, frames_unwritten, events_unwritten (refused by SQLite, or after the first
// refused batch: the record ends there, meta record_ends_s says at which capture time). Schema 2 added buses and frames (one row per frame); schema 3 packs the frames into
// frame_blocks and adds samples.silent and t_decided_s (schema 2 records are still read); schema 4 adds stimulus,
// and reasons bit 128 (stimulus: the sample was not judged while its stimulus was not settled). A run whose
// samples_dropped is not 0 says so in the report.
#include <string_view>

namespace hilgate::record {

inline constexpr int kSchemaVersion = 4;

inline constexpr std::string_view kSchemaSql = R"(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS config(path TEXT, text TEXT);
CREATE TABLE IF NOT EXISTS parameters(idx INTEGER PRIMARY KEY, name TEXT, model TEXT, sensor TEXT, unit TEXT,
  circular INTEGER, source_bus TEXT, source_kind TEXT, source_label TEXT, gate_sigma REAL, confirm_s REAL,
  recover_s REAL);
CREATE TABLE IF NOT EXISTS samples(parameter INTEGER, t_capture_s REAL, t_publish_ns INTEGER, raw INTEGER,
  measured REAL, expected REAL, sigma REAL, residual REAL, ratio REAL, health INTEGER, reasons INTEGER,
  published REAL, publish_status INTEGER, substituted INTEGER, silent INTEGER, t_decided_s REAL);
CREATE TABLE IF NOT EXISTS health(parameter INTEGER, t_s REAL, from_health TEXT, to_health TEXT, reasons TEXT);
CREATE TABLE IF NOT EXISTS faults(name TEXT, target TEXT, active INTEGER, t_s REAL);
CREATE TABLE IF NOT EXISTS fault_windows(name TEXT, target TEXT, type TEXT, start_s REAL, end_s REAL);
CREATE TABLE IF NOT EXISTS outcomes(name TEXT, target TEXT, type TEXT, parameter TEXT, start_s REAL, end_s REAL,
  detected_s REAL, recovered_s REAL, reasons TEXT);
CREATE TABLE IF NOT EXISTS false_alarms(parameter TEXT, t_s REAL, reasons TEXT);
CREATE TABLE IF NOT EXISTS counters(scope TEXT, name TEXT, value INTEGER);
CREATE TABLE IF NOT EXISTS buses(idx INTEGER PRIMARY KEY, name TEXT, kind TEXT, interface TEXT);
CREATE TABLE IF NOT EXISTS frame_blocks(first_t_s REAL, last_t_s REAL, count INTEGER, records BLOB);
CREATE TABLE IF NOT EXISTS stimulus(t_s REAL, device TEXT, quantity TEXT, kind TEXT, commanded REAL, actual REAL,
  settle TEXT, text TEXT);
)";

}  // namespace hilgate::record
