#pragma once
// A thin RAII shell over the SQLite C API for the recorder, the report and the export: a connection and
// prepared statements with positional binds. Errors throw RecordError (start-up, finish and offline tools
// only; the frame path never touches SQLite).
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace hilgate::record {

struct RecordError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class Statement {
  public:
    Statement(sqlite3* db, std::string_view sql);
    ~Statement();
    Statement(Statement&& o) noexcept : stmt_(o.stmt_), db_(o.db_) { o.stmt_ = nullptr; }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;
    Statement& operator=(Statement&&) = delete;

    // Binds are 1-based, as in SQLite.
    Statement& bind(int i, double v);
    Statement& bind(int i, std::int64_t v);
    Statement& bind(int i, std::string_view v);
    Statement& bind_null(int i);
    Statement& bind_blob(int i, std::span<const std::uint8_t> bytes);
    // Runs an INSERT/UPDATE to completion and resets for the next binds.
    void exec();
    // Steps a query: true while a row is available.
    bool step();
    void reset();

    double real(int col) const;
    std::int64_t integer(int col) const;
    std::string text(int col) const;
    std::span<const std::uint8_t> blob(int col) const;  // valid until the next step
    bool is_null(int col) const;
    bool is_real(int col) const;  // a floating-point value (for exact text output)
    int columns() const;
    std::string column_name(int col) const;

  private:
    sqlite3_stmt* stmt_ = nullptr;
    sqlite3* db_;
};

class Database {
  public:
    enum class Mode { create, read_only };
    Database(const std::string& path, Mode mode);
    ~Database();
    Database(const Database&) = delete;
    Database& operator=(const Database&) = delete;

    void exec(std::string_view sql);  // one or more statements, no results
    Statement prepare(std::string_view sql) { return Statement(db_, sql); }
    bool has_table(std::string_view name);
    bool has_column(std::string_view table, std::string_view column);
    const std::string& path() const { return path_; }
    sqlite3* handle() { return db_; }

  private:
    sqlite3* db_ = nullptr;
    std::string path_;
};

// The WHERE clause of the measured samples of a record: schema 3 also records what went out while a source
// was silent (samples.silent = 1), which are no measurements to validate or plot.
inline const char* measured_samples(Database& db) {
    return db.has_column("samples", "silent") ? "silent = 0" : "1";
}

}  // namespace hilgate::record
