#include <filesystem>

#include "bridge/campaign/campaign_outputs.hpp"
#include "bridge/record/sqlite_db.hpp"

namespace hilgate::campaign {

namespace {

constexpr std::string_view kSchema = R"(
CREATE TABLE rows (id INTEGER PRIMARY KEY, classname TEXT, suite TEXT, target TEXT, type TEXT, magnitude_key TEXT,
  magnitude REAL, start_s REAL, cells INTEGER, run INTEGER, errors INTEGER, detected INTEGER, p_detect REAL,
  p_false_alarm REAL, median_ttd_s REAL, max_ttd_s REAL, ttd_s TEXT, accept_max_ttd_s REAL,
  accept_false_alarms INTEGER, accept_p_detect REAL, passed INTEGER, message TEXT);
CREATE TABLE cells (id TEXT PRIMARY KEY, row INTEGER REFERENCES rows(id), classname TEXT, name TEXT, seed INTEGER,
  magnitude REAL, inject_s REAL, applied_s REAL, detected_s REAL, ttd_s REAL, parameter TEXT, reasons TEXT,
  false_alarms INTEGER, verdict TEXT, message TEXT, wall_s REAL, error TEXT);
CREATE TABLE searches (classname TEXT, target TEXT, type TEXT, magnitude_key TEXT, within_s REAL, p_detect REAL,
  resolution REAL, min_detectable REAL, lower REAL, upper REAL, probes TEXT, message TEXT);
)";

void bind_optional(record::Statement& s, int i, const std::optional<double>& v) {
    v ? s.bind(i, *v) : s.bind_null(i);
}

void insert_rows(record::Database& db, const CampaignResult& r) {
    auto s = db.prepare("INSERT INTO rows VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
    for (std::size_t i = 0; i < r.rows.size(); ++i) {
        const RowResult& row = r.rows[i];
        const RowSpec& spec = *row.spec;
        s.bind(1, static_cast<std::int64_t>(i))
            .bind(2, row.classname)
            .bind(3, row.suite)
            .bind(4, spec.target);
        s.bind(5, spec.type).bind(6, spec.magnitude_key).bind(7, spec.magnitude).bind(8, spec.start_s);
        s.bind(9, static_cast<std::int64_t>(row.cells)).bind(10, static_cast<std::int64_t>(row.run));
        s.bind(11, static_cast<std::int64_t>(row.errors)).bind(12, static_cast<std::int64_t>(row.detected));
        s.bind(13, row.p_detect).bind(14, row.p_false_alarm);
        bind_optional(s, 15, row.median_ttd_s());
        bind_optional(s, 16, row.max_ttd_s());
        s.bind(17, nlohmann::json(row.ttd_s).dump()).bind(18, spec.acceptance.max_ttd_s);
        s.bind(19, static_cast<std::int64_t>(spec.acceptance.false_alarms))
            .bind(20, spec.acceptance.p_detect);
        s.bind(21, static_cast<std::int64_t>(row.passed)).bind(22, row.message);
        s.exec();
    }
}

void insert_cells(record::Database& db, const CampaignResult& r) {
    auto s = db.prepare("INSERT INTO cells VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
    for (const auto& cell : r.cells) {
        const CellResult& c = cell.result;
        s.bind(1, cell.id)
            .bind(2, static_cast<std::int64_t>(cell.row))
            .bind(3, cell.classname)
            .bind(4, cell.name);
        s.bind(5, static_cast<std::int64_t>(cell.seed)).bind(6, cell.magnitude).bind(7, c.inject_s);
        bind_optional(s, 8, c.applied_s);
        bind_optional(s, 9, c.detected_s);
        bind_optional(s, 10, c.ttd_s());
        s.bind(11, c.parameter)
            .bind(12, c.reasons)
            .bind(13, static_cast<std::int64_t>(c.false_alarms.size()));
        s.bind(14, to_string(cell.verdict)).bind(15, cell.message).bind(16, c.wall_s).bind(17, c.error);
        s.exec();
    }
}

void insert_searches(record::Database& db, const CampaignResult& r) {
    auto s = db.prepare("INSERT INTO searches VALUES (?,?,?,?,?,?,?,?,?,?,?,?)");
    for (const auto& x : r.searches) {
        const auto& spec = *x.spec;
        nlohmann::json probes = nlohmann::json::array();
        for (const auto& p : x.probes) probes.push_back({p.magnitude, p.p_detect});
        s.bind(1, x.classname)
            .bind(2, spec.row.target)
            .bind(3, spec.row.type)
            .bind(4, spec.row.magnitude_key);
        s.bind(5, spec.row.acceptance.max_ttd_s)
            .bind(6, spec.row.acceptance.p_detect)
            .bind(7, spec.resolution);
        bind_optional(s, 8, x.min_detectable);
        s.bind(9, x.lower).bind(10, x.upper).bind(11, probes.dump()).bind(12, x.message);
        s.exec();
    }
}

}  // namespace

void write_sqlite(const std::string& path, const CampaignConfig&, const CampaignResult& r) {
    std::filesystem::remove(path);  // the run's results alone, not appended to an older run's
    record::Database db(path, record::Database::Mode::create);
    db.exec(kSchema);
    db.exec("BEGIN");
    insert_rows(db, r);
    insert_cells(db, r);
    insert_searches(db, r);
    db.exec("COMMIT");
}

}  // namespace hilgate::campaign
