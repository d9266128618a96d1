// Opening a JobStore: the directory and its lock, the checks of a file found there, the
// pragmas, the migration, and every statement prepared once.
#include <sqlite3.h>

#include <filesystem>
#include <memory>
#include <string>
#include <utility>

#include "service/database_file.h"
#include "service/job_store.h"
#include "service/job_store_impl.h"
#include "service/schema.h"
#include "service/sqlite_connection.h"

namespace rayfarm::service {
namespace {

namespace fs = std::filesystem;

const char* SynchronousPragma(Durability durability) {
    switch (durability) {
        case Durability::kOff:
            return "PRAGMA synchronous = OFF";
        case Durability::kNormal:
            return "PRAGMA synchronous = NORMAL";
        case Durability::kFull:
            return "PRAGMA synchronous = FULL";
    }
    return "PRAGMA synchronous = FULL";
}

// The columns every summary query selects, in JobSummary's order.
#define RAYFARM_SUMMARY_COLUMNS \
    "id, name, owner, state, priority, created_ms, tile_count, tiles_done"

}  // namespace

// One statement a line: a list, better read whole than cut in parts.
Status JobStore::Impl::PrepareAll() {
    RAYFARM_RETURN_IF_ERROR(Set(begin, "BEGIN IMMEDIATE"));
    RAYFARM_RETURN_IF_ERROR(Set(commit, "COMMIT"));
    RAYFARM_RETURN_IF_ERROR(Set(rollback, "ROLLBACK"));
    RAYFARM_RETURN_IF_ERROR(Set(insertJob,
                                "INSERT INTO jobs (name, owner, state, priority, settings, "
                                "bundle_main, bundle_format, created_ms, tile_count) "
                                "VALUES (?1, ?2, 'queued', ?3, ?4, ?5, ?6, ?7, ?8)"));
    RAYFARM_RETURN_IF_ERROR(Set(insertEvent,
                                "INSERT INTO job_events (job_id, at_ms, from_state, to_state, "
                                "reason) VALUES (?1, ?2, ?3, ?4, ?5)"));
    RAYFARM_RETURN_IF_ERROR(
        Set(insertBundleFile,
            "INSERT INTO bundle_files (job_id, name, blob_hash) VALUES (?1, ?2, ?3)"));
    RAYFARM_RETURN_IF_ERROR(Set(selectJob, "SELECT " RAYFARM_SUMMARY_COLUMNS
                                           ", settings, bundle_main, bundle_format FROM jobs "
                                           "WHERE id = ?1"));
    RAYFARM_RETURN_IF_ERROR(Set(selectBundleFiles,
                                "SELECT name, blob_hash FROM bundle_files WHERE job_id = ?1 "
                                "ORDER BY name"));
    RAYFARM_RETURN_IF_ERROR(
        Set(selectJobState, "SELECT state, tile_count FROM jobs WHERE id = ?1"));
    RAYFARM_RETURN_IF_ERROR(Set(
        jobsInState, "SELECT " RAYFARM_SUMMARY_COLUMNS " FROM jobs WHERE state = ?1 ORDER BY id"));
    RAYFARM_RETURN_IF_ERROR(Set(runnableJobs, "SELECT " RAYFARM_SUMMARY_COLUMNS
                                              " FROM jobs WHERE state IN ('queued', 'running') "
                                              "ORDER BY priority DESC, id"));
    RAYFARM_RETURN_IF_ERROR(Set(countByState, "SELECT state, count(*) FROM jobs GROUP BY state"));
    RAYFARM_RETURN_IF_ERROR(Set(listOldest, "SELECT " RAYFARM_SUMMARY_COLUMNS
                                            " FROM jobs WHERE id > ?1 ORDER BY id LIMIT ?2"));
    RAYFARM_RETURN_IF_ERROR(Set(listNewest, "SELECT " RAYFARM_SUMMARY_COLUMNS
                                            " FROM jobs WHERE id < ?1 ORDER BY id DESC LIMIT ?2"));
    RAYFARM_RETURN_IF_ERROR(Set(listOldestInState,
                                "SELECT " RAYFARM_SUMMARY_COLUMNS
                                " FROM jobs WHERE state = ?3 AND id > ?1 ORDER BY id LIMIT ?2"));
    RAYFARM_RETURN_IF_ERROR(Set(
        listNewestInState, "SELECT " RAYFARM_SUMMARY_COLUMNS
                           " FROM jobs WHERE state = ?3 AND id < ?1 ORDER BY id DESC LIMIT ?2"));
    RAYFARM_RETURN_IF_ERROR(Set(updateState, "UPDATE jobs SET state = ?2 WHERE id = ?1"));
    RAYFARM_RETURN_IF_ERROR(Set(updatePriority, "UPDATE jobs SET priority = ?2 WHERE id = ?1"));
    RAYFARM_RETURN_IF_ERROR(Set(selectPriority, "SELECT priority FROM jobs WHERE id = ?1"));
    RAYFARM_RETURN_IF_ERROR(Set(selectHistory,
                                "SELECT at_ms, from_state, to_state, reason FROM job_events "
                                "WHERE job_id = ?1 ORDER BY id"));
    RAYFARM_RETURN_IF_ERROR(Set(insertTile,
                                "INSERT INTO tiles (job_id, tile_index, result, accepted_ms, "
                                "worker) VALUES (?1, ?2, ?3, ?4, ?5) "
                                "ON CONFLICT (job_id, tile_index) DO NOTHING"));
    RAYFARM_RETURN_IF_ERROR(
        Set(countTile, "UPDATE jobs SET tiles_done = tiles_done + 1 WHERE id = ?1"));
    RAYFARM_RETURN_IF_ERROR(
        Set(uncountTile, "UPDATE jobs SET tiles_done = tiles_done - 1 WHERE id = ?1"));
    RAYFARM_RETURN_IF_ERROR(
        Set(deleteTile, "DELETE FROM tiles WHERE job_id = ?1 AND tile_index = ?2"));
    RAYFARM_RETURN_IF_ERROR(Set(selectTileIndices,
                                "SELECT tile_index FROM tiles WHERE job_id = ?1 "
                                "ORDER BY tile_index"));
    RAYFARM_RETURN_IF_ERROR(Set(selectTiles,
                                "SELECT tile_index, result, worker, accepted_ms FROM tiles "
                                "WHERE job_id = ?1 ORDER BY tile_index"));
    RAYFARM_RETURN_IF_ERROR(Set(insertBlob,
                                "INSERT INTO blobs (hash, size, bytes) VALUES (?1, ?2, ?3) "
                                "ON CONFLICT (hash) DO NOTHING"));
    RAYFARM_RETURN_IF_ERROR(Set(blobExists, "SELECT 1 FROM blobs WHERE hash = ?1"));
    RAYFARM_RETURN_IF_ERROR(Set(selectBlob, "SELECT bytes FROM blobs WHERE hash = ?1"));
    RAYFARM_RETURN_IF_ERROR(Set(countBlobs, "SELECT count(*) FROM blobs"));
    return Status::Ok();
}

namespace {

// Refuses a file that is not ours, or newer, or damaged; reads only. Run with checkpoint on
// close off, so that a refused file's write-ahead log is not folded into it either.
Status CheckContents(SqliteConnection& connection) {
    const std::string& path = connection.path();
    Expected<long long> applicationId = connection.QueryInteger("PRAGMA application_id");
    if (!applicationId) {
        return Status::Error(applicationId.status().message() +
                             "; the file is not a database or is damaged: refusing to open it");
    }
    Expected<long long> version = connection.QueryInteger("PRAGMA user_version");
    if (!version) return version.status();
    if (*version > SchemaVersion()) {
        return Status::Error(path + ": written by a newer rayfarm: its schema version is " +
                             std::to_string(*version) + ", this build knows versions up to " +
                             std::to_string(SchemaVersion()) +
                             "; run the newer rayfarm, or move the file away (it is left as "
                             "it is)");
    }
    if (*applicationId != kApplicationId) {
        Expected<long long> tables = connection.QueryInteger("SELECT count(*) FROM sqlite_schema");
        if (!tables) return tables.status();
        if (*applicationId != 0 || *version != 0 || *tables != 0) {
            return Status::Error(path +
                                 ": an SQLite database of another program (application "
                                 "id " +
                                 std::to_string(*applicationId) + ", " + std::to_string(*tables) +
                                 " tables), not rayfarm's state; refusing to open it");
        }
    }
    Expected<std::vector<std::string>> problems = connection.QueryTexts("PRAGMA quick_check");
    if (!problems) {
        return Status::Error(problems.status().message() + "; refusing to open a damaged file");
    }
    if (problems->size() != 1 || problems->front() != "ok") {
        std::string message = path + ": damaged (PRAGMA quick_check): ";
        for (size_t i = 0; i < problems->size() && i < 3; ++i) {
            message += (i ? "; " : "") + (*problems)[i];
        }
        if (problems->size() > 3) message += "; …";
        return Status::Error(message + "; refusing to open it (restore it from a backup)");
    }
    return Status::Ok();
}

Status Configure(SqliteConnection& connection, const JobStoreOptions& options, bool inMemory) {
    RAYFARM_RETURN_IF_ERROR(connection.Execute("PRAGMA foreign_keys = ON"));
    sqlite3_busy_timeout(connection.handle(), options.busyTimeoutMs);
    if (inMemory) return Status::Ok();
    // WAL: a commit appends to the log (one sequential write), readers never block the
    // writer, and a crash leaves each transaction whole or absent.
    Expected<std::vector<std::string>> mode = connection.QueryTexts("PRAGMA journal_mode = WAL");
    if (!mode) return mode.status();
    if (mode->size() != 1 || mode->front() != "wal") {
        return Status::Error(connection.path() + ": cannot switch to WAL mode (journal_mode " +
                             (mode->empty() ? std::string("?") : mode->front()) + ")");
    }
    RAYFARM_RETURN_IF_ERROR(connection.Execute(SynchronousPragma(options.durability)));
    // Checkpoints keep the log short; this bounds the file it leaves between them.
    return connection.Execute("PRAGMA journal_size_limit = 67108864");
}

Status CheckReferences(SqliteConnection& connection) {
    Expected<std::vector<std::string>> broken = connection.QueryTexts("PRAGMA foreign_key_check");
    if (!broken) return broken.status();
    if (!broken->empty()) {
        return Status::Error(connection.path() + ": damaged: " + std::to_string(broken->size()) +
                             " row(s) of table " + broken->front() +
                             " (and maybe others) name rows that do not exist; refusing to open "
                             "it");
    }
    return Status::Ok();
}

}  // namespace

Expected<JobStore> JobStore::Open(const std::filesystem::path& stateDirectory,
                                  JobStoreOptions options) {
    std::error_code error;
    if (fs::create_directories(stateDirectory, error)) {
        fs::permissions(stateDirectory, fs::perms::owner_all, error);
    }
    if (error) {
        return Status::Error(stateDirectory.string() +
                             ": cannot create the state directory: " + error.message());
    }
    Expected<DirectoryLock> lock = DirectoryLock::Take((stateDirectory / kLockFile).string());
    if (!lock) return lock.status();

    const std::string path = (stateDirectory / kDatabaseFile).string();
    const bool exists = fs::exists(path, error);
    if (exists) RAYFARM_RETURN_IF_ERROR(CheckDatabaseFile(path));
    Expected<SqliteConnection> connection = SqliteConnection::Open(
        path, SQLITE_OPEN_READWRITE | (exists ? 0 : SQLITE_OPEN_CREATE) | SQLITE_OPEN_NOMUTEX);
    if (!connection) return connection.status();
    connection->SetCheckpointOnClose(false);
    sqlite3_busy_timeout(connection->handle(), options.busyTimeoutMs);
    RAYFARM_RETURN_IF_ERROR(CheckContents(*connection));
    connection->SetCheckpointOnClose(true);  // the file is ours and whole

    RAYFARM_RETURN_IF_ERROR(Configure(*connection, options, false));
    Expected<int> from = MigrateTo(*connection, SchemaVersion());
    if (!from) return from.status();
    RAYFARM_RETURN_IF_ERROR(CheckReferences(*connection));

    auto impl =
        std::make_unique<Impl>(std::move(options), std::move(*lock), std::move(*connection));
    RAYFARM_RETURN_IF_ERROR(impl->PrepareAll());
    return JobStore(std::move(impl));
}

Expected<JobStore> JobStore::OpenInMemory(JobStoreOptions options) {
    Expected<SqliteConnection> connection = SqliteConnection::Open(
        ":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX);
    if (!connection) return connection.status();
    RAYFARM_RETURN_IF_ERROR(Configure(*connection, options, true));
    Expected<int> from = MigrateTo(*connection, SchemaVersion());
    if (!from) return from.status();
    auto impl = std::make_unique<Impl>(std::move(options), DirectoryLock(), std::move(*connection));
    RAYFARM_RETURN_IF_ERROR(impl->PrepareAll());
    return JobStore(std::move(impl));
}

JobStore::JobStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
JobStore::JobStore(JobStore&&) noexcept = default;
JobStore& JobStore::operator=(JobStore&&) noexcept = default;
JobStore::~JobStore() = default;

const std::string& JobStore::path() const {
    static const std::string kInMemory;
    return impl_->connection.path() == ":memory:" ? kInMemory : impl_->connection.path();
}

int JobStore::SchemaVersion() { return service::SchemaVersion(); }

}  // namespace rayfarm::service
