#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/util/status.h"
#include "service/job_state.h"

namespace rayfarm::service {

// The farm service's durable state: every job, its history, its bundle's blobs and its accepted
// tiles, in one SQLite file under the service's state directory (`rayfarm serve --state DIR`).
// What the scheduler (coordinator/) and the HTTP API build on; both may share one JobStore.
//
// Guarantees
// - Every call is one transaction: after it returns, a kill -9 of the process at any moment
//   loses none of it (with Durability::kNormal, the default; see there for power failures).
//   A call that fails changed nothing.
// - Thread-safe: calls are serialized by a mutex inside (SQLite is used by one connection).
// - One process per state directory: Open takes an exclusive lock (flock, released when the
//   process dies, however it dies), so a second service on the same folder is refused.
// - A file from a newer rayfarm (a higher schema version), a file that is not a database,
//   a truncated one or one that fails PRAGMA quick_check is refused with a message naming the
//   file, and left as it was: the store writes nothing to a file it refuses.
// - Text and bytes from outside (names, settings, results) are bound as SQL parameters, never
//   spliced into SQL; every statement is prepared once, when the store opens.
//
// Errors: a Status that is not ok means the store failed (I/O, a full disk, a damaged page
// found late: the message names the file and gives SQLite's reason) or a request was malformed
// in a way the call's comment names (CreateJob's bundle, ListJobs' limit). The expected
// outcomes of a well-formed request (an unknown job, a move the job's state does not allow, a
// tile already recorded) are values (Outcome), so the API can answer 404/409 and the scheduler
// can ignore duplicates without parsing messages.

//
// How the two users drive it
// - The API, on a submission: MissingBlobs(hashes the client names) -> the client uploads
//   those -> PutBlob each -> CreateJob (queued). Pause/resume/cancel are SetState(kPaused /
//   kQueued / kCanceled, "by WHO"); kRefused answers 409, kUnknownJob 404. Lists: ListJobs
//   with the cursor of the last page. The preview: ForEachTile.
// - The scheduler, at start and after a restart: RunnableJobs() (priority, then age), and
//   per job TileIndices() to skip what is done and ForEachTile() to refill its image. While
//   running: SetState(kRunning) when it deals a job's first tile, RecordTile for every
//   accepted result before it counts as done (kNoChange: a duplicate, drop it), DiscardTile
//   when verification takes one back, SetState(kDone or kFailed) at the end.

using JobId = int64_t;

// How much of an accepted tile a crash can lose. Against a crash of the process (kill -9, a
// bug) every mode loses nothing committed: a commit is in the kernel's page cache when the call
// returns, and WAL makes each transaction all there or absent. The modes differ in what a
// power failure or a kernel crash can take back. bench/store_bench.cpp measures their cost.
enum class Durability {
    // synchronous=OFF: nothing is ever flushed; a power failure can lose recent transactions
    // and even corrupt the file. Benchmarks only.
    kOff,
    // synchronous=NORMAL (the default): the WAL is flushed at each checkpoint, not at each
    // commit. A power failure never corrupts the file but can take back the transactions since
    // the last checkpoint: those tiles are rendered again, and since renders are deterministic
    // the image is the same bytes. Chosen for the service: an fsync per tile costs 5-25x the
    // wall time and 2-5x the CPU per tile (bench/store_bench.cpp) to save, and only on a
    // power loss, seconds of rendering.
    kNormal,
    // synchronous=FULL: the WAL is flushed at every commit; nothing committed is lost even to
    // a power failure. Costs an fsync per accepted tile.
    kFull,
};

struct JobStoreOptions {
    Durability durability = Durability::kNormal;
    // How long a call waits for a lock another connection holds (the sqlite3 tool reading the
    // file, a backup) before failing with "database is locked".
    int busyTimeoutMs = 5000;
    // Milliseconds since 1970-01-01 UTC, for created and event times; tests set it.
    std::function<int64_t()> nowMs;
};

// A job's bundle as stored: the scene's top-level file and format, and every file by name,
// each naming a blob by its BlobHash. Each blob must be stored (PutBlob) before the job is
// created that refers to it.
struct BundleFile {
    std::string name;  // the resolved name the scene reads it by
    std::string hash;  // BlobHash of its bytes
    bool operator==(const BundleFile&) const = default;
};
struct BundleManifest {
    std::string mainFile;
    std::string format;             // e.g. "sdl" or "nff", as the caller names formats
    std::vector<BundleFile> files;  // includes mainFile; names are unique
    bool operator==(const BundleManifest&) const = default;
};

// What a job is created with.
struct NewJob {
    std::string name;
    std::string owner;
    int64_t priority = 0;  // higher is served first
    std::string settings;  // the render settings, encoded by the caller (bytes, e.g. protobuf)
    BundleManifest bundle;
    int64_t tileCount = 0;  // tiles of the render, for progress (0: not known)
};

// A job as listed: everything but its settings and bundle.
struct JobSummary {
    JobId id = 0;
    std::string name;
    std::string owner;
    JobState state = JobState::kQueued;
    int64_t priority = 0;
    int64_t createdMs = 0;
    int64_t tileCount = 0;
    int64_t tilesDone = 0;  // accepted tiles recorded
    bool operator==(const JobSummary&) const = default;
};

struct Job {
    JobSummary summary;
    std::string settings;
    BundleManifest bundle;
};

// One entry of a job's append-only history.
struct StateChange {
    int64_t atMs = 0;
    std::optional<JobState> from;  // none when the job was created
    JobState to = JobState::kQueued;
    std::string reason;  // free text from the caller ("paused by alice", "3 tiles failed")
};

struct AcceptedTile {
    int64_t index = 0;
    std::string result;  // the accepted result's bytes, as recorded
    std::string worker;  // who rendered it (the worker's key or name), as recorded
    int64_t acceptedMs = 0;
};

// A page of ListJobs and where the next one starts.
struct JobPage {
    std::vector<JobSummary> jobs;
    std::optional<JobId> next;  // the cursor of the next page; none when this is the last
};

enum class JobOrder { kOldestFirst, kNewestFirst };

// Keyset pagination: a page is the jobs after the cursor (by id, in `order`), so a job
// submitted while a client pages through never moves a job to another page or shows one twice
// (new jobs take new, larger ids: they show at the end of kOldestFirst, before the first page
// of kNewestFirst).
struct JobQuery {
    std::optional<JobId> after;  // a JobPage::next; none for the first page
    int limit = 100;             // 1..kMaxJobsPerPage
    JobOrder order = JobOrder::kOldestFirst;
    std::optional<JobState> state;  // only jobs in this state
};
inline constexpr int kMaxJobsPerPage = 10000;

// The expected outcomes of a change (see each call for what it means there).
enum class Outcome {
    kApplied,     // the change was made
    kNoChange,    // it was already so: nothing written (idempotent repeats)
    kUnknownJob,  // no job has this id
    kRefused,     // the job's state does not allow it (a finished job, a forbidden move)
};
std::string_view OutcomeName(Outcome outcome);

struct BlobPut {
    std::string hash;     // BlobHash of the bytes
    bool stored = false;  // false: a blob with this hash was already there (nothing written)
};

class JobStore {
public:
    // The database file and lock file in a state directory.
    static constexpr const char* kDatabaseFile = "rayfarm-state.db";
    static constexpr const char* kLockFile = "rayfarm-state.lock";

    // Opens (creating the directory, mode 0700, and the database as needed) the store in
    // `stateDirectory`, migrating an older schema to this build's in one transaction. Errors:
    // the directory cannot be made or is locked by another process; the file is not an SQLite
    // database, is truncated, fails quick_check, belongs to another program, or is of a newer
    // schema version (the message names the file and both versions); I/O.
    static Expected<JobStore> Open(const std::filesystem::path& stateDirectory,
                                   JobStoreOptions options = {});
    // A store in memory, gone when closed: `rayfarm render --workers N`, tests.
    static Expected<JobStore> OpenInMemory(JobStoreOptions options = {});

    JobStore(JobStore&&) noexcept;
    JobStore& operator=(JobStore&&) noexcept;
    ~JobStore();

    // The database file ("" in memory) and the schema version this build writes.
    const std::string& path() const;
    static int SchemaVersion();

    // Jobs. CreateJob stores a queued job and its first history entry. Errors: a bundle file
    // naming a blob that is not stored (every such name is listed: call MissingBlobs first to
    // answer a client), a name that repeats in the bundle; I/O.
    Expected<JobId> CreateJob(const NewJob& job);
    Expected<std::optional<Job>> GetJob(JobId id);
    Expected<JobPage> ListJobs(const JobQuery& query);
    // Jobs in one state, oldest first.
    Expected<std::vector<JobSummary>> JobsInState(JobState state);
    // Every queued or running job, highest priority first, then oldest first: what the
    // scheduler deals from (and reloads after a restart).
    Expected<std::vector<JobSummary>> RunnableJobs();
    // How many jobs are in each state (states with none are absent): the metrics.
    Expected<std::map<JobState, int64_t>> CountJobsByState();

    // Moves a job to `to` when AllowedTransition allows it, and appends the change to its
    // history with `reason`. kNoChange when the job is already in `to`; kRefused for any other
    // move the graph (job_state.h) does not draw.
    Expected<Outcome> SetState(JobId id, JobState to, std::string_view reason = {});
    // kRefused for a finished job (done, failed, canceled); kNoChange for the same priority.
    Expected<Outcome> SetPriority(JobId id, int64_t priority);
    // Oldest first; empty for an unknown job (every job has its creation entry).
    Expected<std::vector<StateChange>> History(JobId id);

    // Accepted tiles. RecordTile stores a tile's result once: a second record of the same
    // tile is kNoChange and keeps the first result (a backup copy of a straggler, or a result
    // that raced a resume, is the same tile: the image already has it, and no caller needs to
    // tell this race from an error). kRefused when the job is finished (a paused job's
    // in-flight tiles are kept), or the index is negative or not below a known tileCount.
    Expected<Outcome> RecordTile(JobId id, int64_t tileIndex, std::string_view result,
                                 std::string_view worker = {});
    // Takes a recorded tile back out (verification caught its worker lying): kNoChange when it
    // was not recorded. The tile may then be recorded again.
    Expected<Outcome> DiscardTile(JobId id, int64_t tileIndex);
    // The recorded tiles' indices in increasing order: what a resumed job need not render.
    Expected<std::vector<int64_t>> TileIndices(JobId id);
    // Calls `visit` with every recorded tile in increasing index order, one at a time (a job's
    // results can be large): for resuming and the preview. A Status `visit` returns that is
    // not ok stops the walk and is returned. `visit` runs under the store's lock: it must not
    // call the store.
    Status ForEachTile(JobId id, const std::function<Status(const AcceptedTile&)>& visit);

    // Blobs by content. PutBlob stores bytes under their BlobHash unless that hash is stored.
    Expected<BlobPut> PutBlob(std::string_view bytes);
    Expected<std::optional<std::string>> GetBlob(std::string_view hash);
    // The hashes of `hashes` not stored, in the order given (a malformed hash is missing).
    Expected<std::vector<std::string>> MissingBlobs(std::span<const std::string> hashes);
    Expected<int64_t> BlobCount();

private:
    struct Impl;
    explicit JobStore(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace rayfarm::service
