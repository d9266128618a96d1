#include "service/job_store.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <limits>
#include <mutex>
#include <set>
#include <utility>

#include "service/blob_hash.h"
#include "service/database_file.h"
#include "service/schema.h"
#include "service/sqlite_connection.h"

namespace rayfarm::service {
namespace {

namespace fs = std::filesystem;

// The file lock that keeps a second service off the same state directory. flock(2) locks
// are the kernel's: they go with the process, however it ends.
class DirectoryLock {
public:
    DirectoryLock() = default;
    explicit DirectoryLock(int fd) : fd_(fd) {}
    DirectoryLock(DirectoryLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
    DirectoryLock& operator=(DirectoryLock&& other) noexcept {
        std::swap(fd_, other.fd_);
        return *this;
    }
    ~DirectoryLock() {
        if (fd_ >= 0) ::close(fd_);
    }

    static Expected<DirectoryLock> Take(const std::string& path) {
        const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
        if (fd < 0) {
            return Status::Error(path + ": cannot create the lock file: " + std::strerror(errno));
        }
        if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
            const int reason = errno;
            ::close(fd);
            if (reason == EWOULDBLOCK) {
                return Status::Error(path +
                                     ": the state directory is in use by another rayfarm "
                                     "service (it holds this lock); one service per state "
                                     "directory");
            }
            return Status::Error(path + ": cannot lock: " + std::strerror(reason));
        }
        return DirectoryLock(fd);
    }

private:
    int fd_ = -1;
};

int64_t SystemNowMs() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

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

std::string_view OutcomeName(Outcome outcome) {
    switch (outcome) {
        case Outcome::kApplied:
            return "applied";
        case Outcome::kNoChange:
            return "no change";
        case Outcome::kUnknownJob:
            return "unknown job";
        case Outcome::kRefused:
            return "refused";
    }
    return "unknown";
}

struct JobStore::Impl {
    JobStoreOptions options;
    // Destroyed in reverse: the statements, then the connection, then the lock.
    DirectoryLock lock;
    SqliteConnection connection;
    std::mutex mutex;

    SqliteStatement begin, commit, rollback;
    SqliteStatement insertJob, insertEvent, insertBundleFile;
    SqliteStatement selectJob, selectBundleFiles, selectJobState, jobsInState, runnableJobs;
    SqliteStatement countByState;
    SqliteStatement listOldest, listNewest, listOldestInState, listNewestInState;
    SqliteStatement updateState, updatePriority, selectPriority, selectHistory;
    SqliteStatement insertTile, countTile, uncountTile, deleteTile, selectTileIndices, selectTiles;
    SqliteStatement insertBlob, blobExists, selectBlob, countBlobs;

    Impl(JobStoreOptions options_, DirectoryLock lock_, SqliteConnection connection_)
        : options(std::move(options_)), lock(std::move(lock_)), connection(std::move(connection_)) {
        if (!options.nowMs) options.nowMs = SystemNowMs;
    }

    Status PrepareAll();
    Status Set(SqliteStatement& statement, std::string_view sql) {
        Expected<SqliteStatement> prepared = SqliteStatement::Prepare(connection, sql);
        if (!prepared) return prepared.status();
        statement = std::move(*prepared);
        return Status::Ok();
    }

    // Runs `body` inside BEGIN IMMEDIATE ... COMMIT (the write lock from the start, so the
    // transaction never fails half-way for a lock), rolling back when it fails.
    template <typename Body>
    auto InTransaction(Body&& body) -> decltype(body()) {
        {
            SqliteStatement::Use use(begin);
            RAYFARM_RETURN_IF_ERROR(use.Run("begin a transaction"));
        }
        auto result = body();
        if (result.ok()) {
            SqliteStatement::Use use(commit);
            Status committed = use.Run("commit");
            if (committed.ok()) return result;
            result = committed;
        }
        SqliteStatement::Use use(rollback);
        (void)use.Run("roll back");  // the body's or the commit's error is the one to report
        return result;
    }

    static JobSummary ReadSummary(const SqliteStatement::Use& row) {
        JobSummary job;
        job.id = row.Integer(0);
        job.name = row.Text(1);
        job.owner = row.Text(2);
        // The table's CHECK constraint admits only names ParseJobState knows.
        job.state = ParseJobState(row.Text(3)).value_or(JobState::kFailed);
        job.priority = row.Integer(4);
        job.createdMs = row.Integer(5);
        job.tileCount = row.Integer(6);
        job.tilesDone = row.Integer(7);
        return job;
    }

    Expected<std::vector<JobSummary>> ReadSummaries(SqliteStatement::Use& use,
                                                    std::string_view what) {
        std::vector<JobSummary> jobs;
        while (true) {
            Expected<bool> row = use.Step(what);
            if (!row) return row.status();
            if (!*row) return jobs;
            jobs.push_back(ReadSummary(use));
        }
    }

    // The job's state and tile count, or none for an unknown job.
    struct StateRow {
        JobState state;
        int64_t tileCount;
    };
    Expected<std::optional<StateRow>> ReadState(JobId id) {
        SqliteStatement::Use use(selectJobState);
        use.Bind(1, id);
        Expected<bool> row = use.Step("read a job's state");
        if (!row) return row.status();
        if (!*row) return std::optional<StateRow>();
        return std::optional<StateRow>(
            StateRow{ParseJobState(use.Text(0)).value_or(JobState::kFailed), use.Integer(1)});
    }

    Status AppendEvent(JobId id, std::optional<JobState> from, JobState to,
                       std::string_view reason) {
        SqliteStatement::Use use(insertEvent);
        use.Bind(1, id).Bind(2, options.nowMs()).BindText(4, JobStateName(to)).BindText(5, reason);
        if (from) {
            use.BindText(3, JobStateName(*from));
        } else {
            use.BindNull(3);
        }
        return use.Run("append to a job's history");
    }

    Expected<bool> BlobStored(std::string_view hash) {
        SqliteStatement::Use use(blobExists);
        use.BindText(1, hash);
        return use.Step("look a blob up");
    }
};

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

Expected<JobId> JobStore::CreateJob(const NewJob& job) {
    std::set<std::string_view> names;
    for (const BundleFile& file : job.bundle.files) {
        if (!names.insert(file.name).second) {
            return Status::Error("job \"" + job.name + "\": the bundle names \"" + file.name +
                                 "\" twice");
        }
    }
    if (!names.contains(job.bundle.mainFile)) {
        return Status::Error("job \"" + job.name + "\": the bundle's main file \"" +
                             job.bundle.mainFile + "\" is not one of its files");
    }
    if (job.tileCount < 0) {
        return Status::Error("job \"" + job.name + "\": a negative tile count");
    }
    std::lock_guard guard(impl_->mutex);
    return impl_->InTransaction([&]() -> Expected<JobId> {
        std::string missing;
        for (const BundleFile& file : job.bundle.files) {
            Expected<bool> stored = impl_->BlobStored(file.hash);
            if (!stored) return stored.status();
            if (!*stored)
                missing += (missing.empty() ? "" : ", ") + file.name + " (" + file.hash + ")";
        }
        if (!missing.empty()) {
            return Status::Error("job \"" + job.name +
                                 "\": the bundle names blobs that are not stored: " + missing);
        }
        JobId id = 0;
        {
            SqliteStatement::Use use(impl_->insertJob);
            use.BindText(1, job.name)
                .BindText(2, job.owner)
                .Bind(3, job.priority)
                .BindBytes(4, job.settings)
                .BindText(5, job.bundle.mainFile)
                .BindText(6, job.bundle.format)
                .Bind(7, impl_->options.nowMs())
                .Bind(8, job.tileCount);
            RAYFARM_RETURN_IF_ERROR(use.Run("create a job"));
            id = impl_->connection.LastInsertRowId();
        }
        for (const BundleFile& file : job.bundle.files) {
            SqliteStatement::Use use(impl_->insertBundleFile);
            use.Bind(1, id).BindText(2, file.name).BindText(3, file.hash);
            RAYFARM_RETURN_IF_ERROR(use.Run("record a bundle file"));
        }
        RAYFARM_RETURN_IF_ERROR(impl_->AppendEvent(id, std::nullopt, JobState::kQueued, "created"));
        return id;
    });
}

Expected<std::optional<Job>> JobStore::GetJob(JobId id) {
    std::lock_guard guard(impl_->mutex);
    Job job;
    {
        SqliteStatement::Use use(impl_->selectJob);
        use.Bind(1, id);
        Expected<bool> row = use.Step("read a job");
        if (!row) return row.status();
        if (!*row) return std::optional<Job>();
        job.summary = Impl::ReadSummary(use);
        job.settings = use.Bytes(8);
        job.bundle.mainFile = use.Text(9);
        job.bundle.format = use.Text(10);
    }
    SqliteStatement::Use use(impl_->selectBundleFiles);
    use.Bind(1, id);
    while (true) {
        Expected<bool> row = use.Step("read a job's bundle");
        if (!row) return row.status();
        if (!*row) break;
        job.bundle.files.push_back({use.Text(0), use.Text(1)});
    }
    return std::optional<Job>(std::move(job));
}

Expected<JobPage> JobStore::ListJobs(const JobQuery& query) {
    if (query.limit < 1 || query.limit > kMaxJobsPerPage) {
        return Status::Error("a page holds 1 to " + std::to_string(kMaxJobsPerPage) +
                             " jobs, not " + std::to_string(query.limit));
    }
    const bool newestFirst = query.order == JobOrder::kNewestFirst;
    const JobId start =
        query.after.value_or(newestFirst ? std::numeric_limits<JobId>::max() : JobId(0));
    std::lock_guard guard(impl_->mutex);
    SqliteStatement& statement =
        query.state ? (newestFirst ? impl_->listNewestInState : impl_->listOldestInState)
                    : (newestFirst ? impl_->listNewest : impl_->listOldest);
    SqliteStatement::Use use(statement);
    use.Bind(1, start).Bind(2, query.limit);
    if (query.state) use.BindText(3, JobStateName(*query.state));
    Expected<std::vector<JobSummary>> jobs = impl_->ReadSummaries(use, "list jobs");
    if (!jobs) return jobs.status();
    JobPage page;
    page.jobs = std::move(*jobs);
    // A full page may be followed by more; the client's next call says (it may be empty).
    if (int(page.jobs.size()) == query.limit) page.next = page.jobs.back().id;
    return page;
}

Expected<std::vector<JobSummary>> JobStore::JobsInState(JobState state) {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->jobsInState);
    use.BindText(1, JobStateName(state));
    return impl_->ReadSummaries(use, "list jobs by state");
}

Expected<std::vector<JobSummary>> JobStore::RunnableJobs() {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->runnableJobs);
    return impl_->ReadSummaries(use, "list runnable jobs");
}

Expected<std::map<JobState, int64_t>> JobStore::CountJobsByState() {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->countByState);
    std::map<JobState, int64_t> counts;
    while (true) {
        Expected<bool> row = use.Step("count jobs by state");
        if (!row) return row.status();
        if (!*row) return counts;
        if (std::optional<JobState> state = ParseJobState(use.Text(0))) {
            counts[*state] = use.Integer(1);
        }
    }
}

Expected<Outcome> JobStore::SetState(JobId id, JobState to, std::string_view reason) {
    std::lock_guard guard(impl_->mutex);
    return impl_->InTransaction([&]() -> Expected<Outcome> {
        Expected<std::optional<Impl::StateRow>> current = impl_->ReadState(id);
        if (!current) return current.status();
        if (!*current) return Outcome::kUnknownJob;
        const JobState from = (*current)->state;
        if (from == to) return Outcome::kNoChange;
        if (!AllowedTransition(from, to)) return Outcome::kRefused;
        {
            SqliteStatement::Use use(impl_->updateState);
            use.Bind(1, id).BindText(2, JobStateName(to));
            RAYFARM_RETURN_IF_ERROR(use.Run("change a job's state"));
        }
        RAYFARM_RETURN_IF_ERROR(impl_->AppendEvent(id, from, to, reason));
        return Outcome::kApplied;
    });
}

Expected<Outcome> JobStore::SetPriority(JobId id, int64_t priority) {
    std::lock_guard guard(impl_->mutex);
    return impl_->InTransaction([&]() -> Expected<Outcome> {
        Expected<std::optional<Impl::StateRow>> current = impl_->ReadState(id);
        if (!current) return current.status();
        if (!*current) return Outcome::kUnknownJob;
        if (IsFinal((*current)->state)) return Outcome::kRefused;
        {
            SqliteStatement::Use use(impl_->selectPriority);
            use.Bind(1, id);
            Expected<bool> row = use.Step("read a job's priority");
            if (!row) return row.status();
            if (*row && use.Integer(0) == priority) return Outcome::kNoChange;
        }
        SqliteStatement::Use use(impl_->updatePriority);
        use.Bind(1, id).Bind(2, priority);
        RAYFARM_RETURN_IF_ERROR(use.Run("change a job's priority"));
        return Outcome::kApplied;
    });
}

Expected<std::vector<StateChange>> JobStore::History(JobId id) {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->selectHistory);
    use.Bind(1, id);
    std::vector<StateChange> changes;
    while (true) {
        Expected<bool> row = use.Step("read a job's history");
        if (!row) return row.status();
        if (!*row) return changes;
        StateChange change;
        change.atMs = use.Integer(0);
        if (!use.IsNull(1)) change.from = ParseJobState(use.Text(1));
        change.to = ParseJobState(use.Text(2)).value_or(JobState::kFailed);
        change.reason = use.Text(3);
        changes.push_back(std::move(change));
    }
}

Expected<Outcome> JobStore::RecordTile(JobId id, int64_t tileIndex, std::string_view result,
                                       std::string_view worker) {
    if (tileIndex < 0) return Outcome::kRefused;
    std::lock_guard guard(impl_->mutex);
    return impl_->InTransaction([&]() -> Expected<Outcome> {
        Expected<std::optional<Impl::StateRow>> current = impl_->ReadState(id);
        if (!current) return current.status();
        if (!*current) return Outcome::kUnknownJob;
        if (IsFinal((*current)->state)) return Outcome::kRefused;
        const int64_t tileCount = (*current)->tileCount;
        if (tileCount > 0 && tileIndex >= tileCount) return Outcome::kRefused;
        {
            SqliteStatement::Use use(impl_->insertTile);
            use.Bind(1, id)
                .Bind(2, tileIndex)
                .BindBytes(3, result)
                .Bind(4, impl_->options.nowMs())
                .BindText(5, worker);
            RAYFARM_RETURN_IF_ERROR(use.Run("record a tile"));
        }
        if (impl_->connection.Changes() == 0) return Outcome::kNoChange;
        SqliteStatement::Use use(impl_->countTile);
        use.Bind(1, id);
        RAYFARM_RETURN_IF_ERROR(use.Run("count a tile"));
        return Outcome::kApplied;
    });
}

Expected<Outcome> JobStore::DiscardTile(JobId id, int64_t tileIndex) {
    std::lock_guard guard(impl_->mutex);
    return impl_->InTransaction([&]() -> Expected<Outcome> {
        Expected<std::optional<Impl::StateRow>> current = impl_->ReadState(id);
        if (!current) return current.status();
        if (!*current) return Outcome::kUnknownJob;
        {
            SqliteStatement::Use use(impl_->deleteTile);
            use.Bind(1, id).Bind(2, tileIndex);
            RAYFARM_RETURN_IF_ERROR(use.Run("discard a tile"));
        }
        if (impl_->connection.Changes() == 0) return Outcome::kNoChange;
        SqliteStatement::Use use(impl_->uncountTile);
        use.Bind(1, id);
        RAYFARM_RETURN_IF_ERROR(use.Run("uncount a tile"));
        return Outcome::kApplied;
    });
}

Expected<std::vector<int64_t>> JobStore::TileIndices(JobId id) {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->selectTileIndices);
    use.Bind(1, id);
    std::vector<int64_t> indices;
    while (true) {
        Expected<bool> row = use.Step("list a job's tiles");
        if (!row) return row.status();
        if (!*row) return indices;
        indices.push_back(use.Integer(0));
    }
}

Status JobStore::ForEachTile(JobId id, const std::function<Status(const AcceptedTile&)>& visit) {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->selectTiles);
    use.Bind(1, id);
    AcceptedTile tile;
    while (true) {
        Expected<bool> row = use.Step("read a job's tiles");
        if (!row) return row.status();
        if (!*row) return Status::Ok();
        tile.index = use.Integer(0);
        tile.result = use.Bytes(1);
        tile.worker = use.Text(2);
        tile.acceptedMs = use.Integer(3);
        RAYFARM_RETURN_IF_ERROR(visit(tile));
    }
}

Expected<BlobPut> JobStore::PutBlob(std::string_view bytes) {
    BlobPut put{BlobHash(bytes), false};  // hashed before the lock: blobs can be large
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->insertBlob);
    use.BindText(1, put.hash).Bind(2, static_cast<long long>(bytes.size())).BindBytes(3, bytes);
    RAYFARM_RETURN_IF_ERROR(use.Run("store a blob"));
    put.stored = impl_->connection.Changes() > 0;
    return put;
}

Expected<std::optional<std::string>> JobStore::GetBlob(std::string_view hash) {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->selectBlob);
    use.BindText(1, hash);
    Expected<bool> row = use.Step("read a blob");
    if (!row) return row.status();
    if (!*row) return std::optional<std::string>();
    return std::optional<std::string>(use.Bytes(0));
}

Expected<std::vector<std::string>> JobStore::MissingBlobs(std::span<const std::string> hashes) {
    std::lock_guard guard(impl_->mutex);
    std::vector<std::string> missing;
    for (const std::string& hash : hashes) {
        Expected<bool> stored = impl_->BlobStored(hash);
        if (!stored) return stored.status();
        if (!*stored) missing.push_back(hash);
    }
    return missing;
}

Expected<int64_t> JobStore::BlobCount() {
    std::lock_guard guard(impl_->mutex);
    SqliteStatement::Use use(impl_->countBlobs);
    Expected<bool> row = use.Step("count blobs");
    if (!row) return row.status();
    return int64_t(use.Integer(0));
}

}  // namespace rayfarm::service
