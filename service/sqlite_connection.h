#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/util/status.h"

struct sqlite3;
struct sqlite3_stmt;

namespace rayfarm::service {

// A thin owner of one SQLite connection (sqlite3*) and of the statements prepared on it. Only
// the store's own files use it; it keeps SQLite's C API and its error codes in one place.
// Every error message names the database file.
class SqliteConnection {
public:
    // Opens `path` with sqlite3_open_v2 `flags` (SQLITE_OPEN_*). Errors name the file.
    static Expected<SqliteConnection> Open(const std::string& path, int flags);

    SqliteConnection(SqliteConnection&& other) noexcept;
    SqliteConnection& operator=(SqliteConnection&& other) noexcept;
    SqliteConnection(const SqliteConnection&) = delete;
    SqliteConnection& operator=(const SqliteConnection&) = delete;
    ~SqliteConnection();

    // Runs SQL text of our own (never text from outside: it is not bound, and may hold
    // several statements). For schema and one-time set-up only; operations use statements.
    Status Execute(const char* sql);
    // The one integer a PRAGMA (or any single-value query of our own) answers.
    Expected<long long> QueryInteger(const char* sql);
    // Every row's first column as text (PRAGMA quick_check, journal_mode).
    Expected<std::vector<std::string>> QueryTexts(const char* sql);

    // Rows the last INSERT, UPDATE or DELETE changed (0 for an INSERT that met ON CONFLICT DO
    // NOTHING), and the rowid of the last INSERT.
    int Changes() const;
    long long LastInsertRowId() const;
    // SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE: while a file is being checked, closing must not
    // checkpoint a WAL into a file that is about to be refused.
    void SetCheckpointOnClose(bool checkpoint);

    // "FILE: WHAT: SQLite's message (code)", for the last failed call on this connection.
    std::string ErrorText(std::string_view what) const;

    sqlite3* handle() const { return db_; }
    const std::string& path() const { return path_; }

private:
    SqliteConnection(std::string path, sqlite3* db) : path_(std::move(path)), db_(db) {}

    std::string path_;
    sqlite3* db_ = nullptr;
};

// A statement prepared once (SQLITE_PREPARE_PERSISTENT) and reused for every call. Values are
// bound by position (1-based, as SQLite counts) and never spliced into SQL. A Use is one
// execution: it resets the statement and clears its bindings when it ends, so bound text or
// bytes (bound without a copy) need only outlive the Use.
class SqliteStatement {
public:
    SqliteStatement() = default;  // none yet: Prepare one before a Use
    static Expected<SqliteStatement> Prepare(const SqliteConnection& connection,
                                             std::string_view sql);

    SqliteStatement(SqliteStatement&& other) noexcept;
    SqliteStatement& operator=(SqliteStatement&& other) noexcept;
    SqliteStatement(const SqliteStatement&) = delete;
    SqliteStatement& operator=(const SqliteStatement&) = delete;
    ~SqliteStatement();

    class Use {
    public:
        explicit Use(SqliteStatement& statement) : statement_(statement) {}
        Use(const Use&) = delete;
        Use& operator=(const Use&) = delete;
        ~Use();

        Use& Bind(int index, long long value);
        Use& BindText(int index, std::string_view text);
        Use& BindBytes(int index, std::string_view bytes);
        Use& BindNull(int index);

        // Steps once: true with a row to read, false when done. An error (a bind that failed
        // earlier, a constraint, I/O) is a Status naming the file and `what`.
        Expected<bool> Step(std::string_view what);
        // Steps to the end, for a statement that returns no rows.
        Status Run(std::string_view what);

        long long Integer(int column) const;
        bool IsNull(int column) const;
        std::string Text(int column) const;
        std::string Bytes(int column) const;

    private:
        SqliteStatement& statement_;
        int bindError_ = 0;  // the first failed bind's code, reported by Step
    };

private:
    SqliteStatement(std::string path, sqlite3_stmt* statement)
        : path_(std::move(path)), statement_(statement) {}
    std::string ErrorText(std::string_view what, int code) const;

    std::string path_;  // the database's, for error messages
    sqlite3_stmt* statement_ = nullptr;
};

}  // namespace rayfarm::service
