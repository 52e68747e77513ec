#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bridge/record/sqlite_db.hpp"
#include "bridge/report/html_report.hpp"

namespace hilgate::report {

std::string write_report_beside(const std::string& db_path) {
    record::Database db(db_path, record::Database::Mode::read_only);
    const ReportOptions options;
    const auto run = load_run(db, options);
    const auto base = std::filesystem::path(db_path).replace_extension("").string();
    std::ofstream(base + ".html") << html_report(run, options);
    std::ofstream(base + ".json") << json_summary(run, options).dump(2) << '\n';
    return base;
}

}  // namespace hilgate::report
