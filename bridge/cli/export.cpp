// `hilgate export RUN.db --csv DIR | --a429 FILE`: a recorded run as CSV tables or ARINC-429 word text.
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
    std::string db_path, csv_dir, a429_path;
    bool per_parameter = false;
    app.add_option("RUN.db", db_path, "the record of a run")->required();
    app.add_option("--csv", csv_dir, "write one CSV per table into DIR");
    app.add_flag("--per-parameter", per_parameter, "with --csv: also DIR/samples/<parameter>.csv");
    app.add_option("--a429", a429_path, "write the received ARINC-429 words as text into FILE");
    if (!parse(app, argc, argv, export_manual())) return 0;
    if (csv_dir.empty() && a429_path.empty())
        throw UsageError("nothing to do: give --csv DIR and/or --a429 FILE");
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
    return 0;
}

std::string export_manual() {
    return R"(hilgate export - a recorded run (RUN.db) as CSV tables or ARINC-429 word text

SYNOPSIS
  hilgate export RUN.db [--csv DIR [--per-parameter]] [--a429 FILE]

DESCRIPTION
  --csv DIR writes one CSV file per table of the record (meta, config, parameters, samples, health,
  faults, fault_windows, outcomes, false_alarms, counters), header row first, reals in the shortest text
  that reads back exactly. samples.parameter is parameters.idx. --per-parameter adds
  DIR/samples/<parameter>.csv with that parameter's samples only.
  --a429 FILE writes every received ARINC-429 word of the parameters read from a429 buses, in arrival
  order, one per line: t_capture_s bus label(octal) sdi ssm word(hex, wire order) parameter.
  (candump export needs raw CAN frames in the record, which runs do not record yet.)

OPTIONS
  --csv DIR          directory for the CSV files (created)
  --per-parameter    one samples file per parameter as well
  --a429 FILE        the ARINC-429 words as text

EXAMPLES
  hilgate export runs/demo.db --csv /tmp/demo-csv
  hilgate export runs/demo.db --a429 /tmp/demo-words.txt

EXIT STATUS
  0 exported; 2 bad options, or RUN.db is missing or not a hilgate record.
)";
}

}  // namespace hilgate::cli
