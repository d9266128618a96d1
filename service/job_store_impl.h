#pragma once

// The inside of JobStore (service/job_store.h), shared by its two files: job_store_open.cpp
// opens the file and prepares the statements, job_store.cpp runs them. Private to service/.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "service/job_store.h"
#include "service/sqlite_connection.h"

namespace rayfarm::service {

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

inline int64_t SystemNowMs() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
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

    // Steps `use` to its last row, each turned into a T by `read(use)`.
    template <typename T, typename Read>
    static Expected<std::vector<T>> ReadAll(SqliteStatement::Use& use, std::string_view what,
                                            const Read& read) {
        std::vector<T> rows;
        while (true) {
            Expected<bool> row = use.Step(what);
            if (!row) return row.status();
            if (!*row) return rows;
            rows.push_back(read(use));
        }
    }

    static Expected<std::vector<JobSummary>> ReadSummaries(SqliteStatement::Use& use,
                                                           std::string_view what) {
        return ReadAll<JobSummary>(use, what, ReadSummary);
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

}  // namespace rayfarm::service
