#include "service/sqlite_connection.h"

#include <sqlite3.h>

#include <utility>

namespace rayfarm::service {

Expected<SqliteConnection> SqliteConnection::Open(const std::string& path, int flags) {
    sqlite3* db = nullptr;
    const int code = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
    if (code != SQLITE_OK) {
        std::string message = path + ": cannot open the database: " +
                              (db ? sqlite3_errmsg(db) : sqlite3_errstr(code));
        sqlite3_close(db);  // a handle is returned even on most failures
        return Status::Error(std::move(message));
    }
    sqlite3_extended_result_codes(db, 1);
    return SqliteConnection(path, db);
}

SqliteConnection::SqliteConnection(SqliteConnection&& other) noexcept
    : path_(std::move(other.path_)), db_(std::exchange(other.db_, nullptr)) {}

SqliteConnection& SqliteConnection::operator=(SqliteConnection&& other) noexcept {
    if (this != &other) {
        sqlite3_close(db_);
        path_ = std::move(other.path_);
        db_ = std::exchange(other.db_, nullptr);
    }
    return *this;
}

// Statements are finalized first (the store owns them and destroys them before this), so
// sqlite3_close succeeds; a leaked statement would make it fail, which CHECKs.
SqliteConnection::~SqliteConnection() {
    if (db_) RAYFARM_CHECK(sqlite3_close(db_) == SQLITE_OK);
}

std::string SqliteConnection::ErrorText(std::string_view what) const {
    return path_ + ": " + std::string(what) + ": " + sqlite3_errmsg(db_) + " (SQLite code " +
           std::to_string(sqlite3_extended_errcode(db_)) + ")";
}

int SqliteConnection::Changes() const { return sqlite3_changes(db_); }

long long SqliteConnection::LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }

void SqliteConnection::SetCheckpointOnClose(bool checkpoint) {
    sqlite3_db_config(db_, SQLITE_DBCONFIG_NO_CKPT_ON_CLOSE, checkpoint ? 0 : 1, nullptr);
}

Status SqliteConnection::Execute(const char* sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
        std::string message = path_ + ": " + (error ? error : sqlite3_errmsg(db_)) +
                              " (SQLite code " + std::to_string(sqlite3_extended_errcode(db_)) +
                              ")";
        sqlite3_free(error);
        return Status::Error(std::move(message));
    }
    return Status::Ok();
}

Expected<long long> SqliteConnection::QueryInteger(const char* sql) {
    Expected<SqliteStatement> statement = SqliteStatement::Prepare(*this, sql);
    if (!statement) return statement.status();
    SqliteStatement::Use use(*statement);
    Expected<bool> row = use.Step(sql);
    if (!row) return row.status();
    if (!*row) return Status::Error(path_ + ": " + sql + " returned no row");
    return use.Integer(0);
}

Expected<std::vector<std::string>> SqliteConnection::QueryTexts(const char* sql) {
    Expected<SqliteStatement> statement = SqliteStatement::Prepare(*this, sql);
    if (!statement) return statement.status();
    SqliteStatement::Use use(*statement);
    std::vector<std::string> texts;
    while (true) {
        Expected<bool> row = use.Step(sql);
        if (!row) return row.status();
        if (!*row) break;
        texts.push_back(use.Text(0));
    }
    return texts;
}

Expected<SqliteStatement> SqliteStatement::Prepare(const SqliteConnection& connection,
                                                   std::string_view sql) {
    sqlite3_stmt* statement = nullptr;
    const int code = sqlite3_prepare_v3(connection.handle(), sql.data(), int(sql.size()),
                                        SQLITE_PREPARE_PERSISTENT, &statement, nullptr);
    if (code != SQLITE_OK) {
        return Status::Error(connection.ErrorText("cannot prepare \"" + std::string(sql) + "\""));
    }
    RAYFARM_CHECK(statement != nullptr);  // our SQL is never empty
    return SqliteStatement(connection.path(), statement);
}

SqliteStatement::SqliteStatement(SqliteStatement&& other) noexcept
    : path_(std::move(other.path_)), statement_(std::exchange(other.statement_, nullptr)) {}

SqliteStatement& SqliteStatement::operator=(SqliteStatement&& other) noexcept {
    if (this != &other) {
        sqlite3_finalize(statement_);
        path_ = std::move(other.path_);
        statement_ = std::exchange(other.statement_, nullptr);
    }
    return *this;
}

SqliteStatement::~SqliteStatement() { sqlite3_finalize(statement_); }

std::string SqliteStatement::ErrorText(std::string_view what, int code) const {
    sqlite3* db = sqlite3_db_handle(statement_);
    // sqlite3_step sets the connection's message; the store is serialized, so it is ours.
    return path_ + ": " + std::string(what) + ": " + sqlite3_errmsg(db) + " (SQLite code " +
           std::to_string(code) + ")";
}

SqliteStatement::Use::~Use() {
    sqlite3_reset(statement_.statement_);
    sqlite3_clear_bindings(statement_.statement_);
}

SqliteStatement::Use& SqliteStatement::Use::Bind(int index, long long value) {
    const int code = sqlite3_bind_int64(statement_.statement_, index, value);
    if (code != SQLITE_OK && bindError_ == 0) bindError_ = code;
    return *this;
}

// SQLITE_STATIC: no copy; the caller's bytes outlive this Use, whose end clears the bindings.
SqliteStatement::Use& SqliteStatement::Use::BindText(int index, std::string_view text) {
    // An empty view may have no data pointer, which SQLite would bind as NULL.
    const char* data = text.data() ? text.data() : "";
    const int code = sqlite3_bind_text64(statement_.statement_, index, data, text.size(),
                                         SQLITE_STATIC, SQLITE_UTF8);
    if (code != SQLITE_OK && bindError_ == 0) bindError_ = code;
    return *this;
}

SqliteStatement::Use& SqliteStatement::Use::BindBytes(int index, std::string_view bytes) {
    // A zero-length blob is still a blob (not NULL): bind it as zeroblob(0).
    const int code = bytes.empty() ? sqlite3_bind_zeroblob(statement_.statement_, index, 0)
                                   : sqlite3_bind_blob64(statement_.statement_, index, bytes.data(),
                                                         bytes.size(), SQLITE_STATIC);
    if (code != SQLITE_OK && bindError_ == 0) bindError_ = code;
    return *this;
}

SqliteStatement::Use& SqliteStatement::Use::BindNull(int index) {
    const int code = sqlite3_bind_null(statement_.statement_, index);
    if (code != SQLITE_OK && bindError_ == 0) bindError_ = code;
    return *this;
}

Expected<bool> SqliteStatement::Use::Step(std::string_view what) {
    if (bindError_ != 0) {
        return Status::Error(statement_.path_ + ": " + std::string(what) +
                             ": a value cannot be bound: " + sqlite3_errstr(bindError_));
    }
    const int code = sqlite3_step(statement_.statement_);
    if (code == SQLITE_ROW) return true;
    if (code == SQLITE_DONE) return false;
    return Status::Error(statement_.ErrorText(what, code));
}

Status SqliteStatement::Use::Run(std::string_view what) {
    while (true) {
        Expected<bool> row = Step(what);
        if (!row) return row.status();
        if (!*row) return Status::Ok();
    }
}

long long SqliteStatement::Use::Integer(int column) const {
    return sqlite3_column_int64(statement_.statement_, column);
}

bool SqliteStatement::Use::IsNull(int column) const {
    return sqlite3_column_type(statement_.statement_, column) == SQLITE_NULL;
}

std::string SqliteStatement::Use::Text(int column) const {
    const auto* text =
        reinterpret_cast<const char*>(sqlite3_column_text(statement_.statement_, column));
    const int size = sqlite3_column_bytes(statement_.statement_, column);
    return text ? std::string(text, size_t(size)) : std::string();
}

std::string SqliteStatement::Use::Bytes(int column) const {
    const void* bytes = sqlite3_column_blob(statement_.statement_, column);
    const int size = sqlite3_column_bytes(statement_.statement_, column);
    return bytes ? std::string(static_cast<const char*>(bytes), size_t(size)) : std::string();
}

}  // namespace rayfarm::service
