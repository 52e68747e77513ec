// `hilgate export RUN.db --csv DIR | --a429 FILE | --candump FILE`: a recorded run as CSV tables, ARINC-429
// word text or a can-utils log.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "bridge/cli/command.hpp"
#include "bridge/record/export.hpp"
#include "bridge/record/sqlite_db.hpp"

namespace hilgate::cli {

std::string export_manual();

int run_export(int argc, char** argv) {
    CLI::App app{"export a recorded run", "hilgate export"};
    std::string db_path, csv_dir, a429_path, candump_path, direction = "both";
    bool per_parameter = false;
    app.add_option("RUN.db", db_path, "the record of a run")->required();
    app.add_option("--csv", csv_dir, "write one CSV per table into DIR");
    app.add_flag("--per-parameter", per_parameter, "with --csv: also DIR/samples/<parameter>.csv");
    app.add_option("--a429", a429_path, "write the received ARINC-429 words as text into FILE");
    app.add_option("--candump", candump_path, "write the recorded CAN frames as a can-utils log into FILE");
    app.add_option("--direction", direction, "with --candump: in, out or both (default both)")
        ->check(CLI::IsMember({"in", "out", "both"}));
    if (!parse(app, argc, argv, export_manual())) return 0;
    if (csv_dir.empty() && a429_path.empty() && candump_path.empty())
        throw UsageError("nothing to do: give --csv DIR, --a429 FILE and/or --candump FILE");
    if (!std::filesystem::is_regular_file(db_path)) throw UsageError(db_path + ": no such record");
    record::Database db(db_path, record::Database::Mode::read_only);
    if (!db.has_table("samples")) throw UsageError(db_path + ": not a hilgate record");
    if (!csv_dir.empty()) {
        const auto files = record::export_csv(db, csv_dir, per_parameter);
        std::cerr << "hilgate export: " << files << " CSV files in " << csv_dir << '\n';
    }
    if (!a429_path.empty()) {
        const auto words = record::export_a429(db, a429_path);
        std::cerr << "hilgate export: " << words << " ARINC-429 words in " << a429_path << '\n';
    }
    if (!candump_path.empty()) {
        const auto frames = record::export_candump(db, candump_path, direction);
        std::cerr << "hilgate export: " << frames << " CAN frames in " << candump_path
                  << (db.has_table("frame_blocks") || db.has_table("frames") ? "" : " (the record predates raw frames)") << '\n';
    }
    return 0;
}

std::string export_manual() {
    return R"(hilgate export - a recorded run (RUN.db) as CSV tables, ARINC-429 word text or a candump log

SYNOPSIS
  hilgate export RUN.db [--csv DIR [--per-parameter]] [--a429 FILE] [--candump FILE [--direction D]]

DESCRIPTION
  --csv DIR writes one CSV file per table of the record (meta, config, parameters, samples, health,
  faults, fault_windows, outcomes, false_alarms, counters, buses), header row first, reals in the
  shortest text that reads back exactly, and frames.csv with every raw frame in and out (bus, kind 0
  ARINC-429 / 1 CAN, direction 0 in / 1 out, id, flags, len, data in hex, t_capture_s, t_capture_ns),
  unpacked from the record's frame_blocks. samples.parameter is parameters.idx. --per-parameter adds
  DIR/samples/<parameter>.csv with that parameter's samples only.
  --a429 FILE writes the ARINC-429 words in arrival order, one per line. When the record holds raw
  frames (every word in and out of every a429 bus): t_capture_s bus in|out label(octal) sdi ssm
  word(hex, wire order). Otherwise (older records) the words of the validated parameters:
  t_capture_s bus label sdi ssm word parameter. The first line (a # comment) names the columns.
  --candump FILE writes the recorded CAN frames in the can-utils log format, as `candump -l` does:
  (seconds.microseconds) IFACE ID#DATA, 3 hex digits for 11-bit and 8 for 29-bit ids, ID#R for
  remote frames, ID##<flags>DATA for CAN FD. IFACE is the bus's interface (e.g. vcan0), else its
  name. `canplayer -I FILE` plays it back (map interfaces with vcan1=can0), `log2asc` converts it.

OPTIONS
  --csv DIR          directory for the CSV files (created)
  --per-parameter    one samples file per parameter as well
  --a429 FILE        the ARINC-429 words as text
  --candump FILE     the CAN frames as a can-utils log
  --direction D      in (received), out (republished / emulated) or both (default)

EXAMPLES
  hilgate export runs/demo.db --csv /tmp/demo-csv
  hilgate export runs/demo.db --a429 /tmp/demo-words.txt
  hilgate export runs/can-bench.db --candump /tmp/can.log && canplayer -I /tmp/can.log vcan0=can0

EXIT STATUS
  0 exported; 2 bad options, or RUN.db is missing or not a hilgate record.
)";
}

}  // namespace hilgate::cli
