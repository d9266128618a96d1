#include "service/schema.h"

#include <array>
#include <string>

namespace rayfarm::service {
namespace {

// Version 1: jobs, their append-only history, bundles by blob hash, accepted tiles.
constexpr const char* kVersion1 = R"sql(
CREATE TABLE jobs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,  -- AUTOINCREMENT: an id is never reused
    name TEXT NOT NULL,
    owner TEXT NOT NULL,
    state TEXT NOT NULL
        CHECK (state IN ('queued', 'running', 'paused', 'done', 'failed', 'canceled')),
    priority INTEGER NOT NULL,
    settings BLOB NOT NULL,        -- the render settings, encoded by the caller
    bundle_main TEXT NOT NULL,     -- the bundle's top-level scene file
    bundle_format TEXT NOT NULL,   -- its format, as the caller names it
    created_ms INTEGER NOT NULL    -- milliseconds since 1970-01-01 UTC
);
CREATE INDEX jobs_by_state ON jobs (state, id);

CREATE TABLE job_events (
    id INTEGER PRIMARY KEY,
    job_id INTEGER NOT NULL REFERENCES jobs (id),
    at_ms INTEGER NOT NULL,
    from_state TEXT,               -- NULL when the job was created
    to_state TEXT NOT NULL,
    reason TEXT NOT NULL
);
CREATE INDEX job_events_by_job ON job_events (job_id, id);
CREATE TRIGGER job_events_are_never_updated BEFORE UPDATE ON job_events
BEGIN SELECT RAISE(ABORT, 'job_events is append-only'); END;
CREATE TRIGGER job_events_are_never_deleted BEFORE DELETE ON job_events
BEGIN SELECT RAISE(ABORT, 'job_events is append-only'); END;

CREATE TABLE blobs (
    hash TEXT PRIMARY KEY,         -- SHA-256 of bytes, 64 lower-case hex digits
    size INTEGER NOT NULL,
    bytes BLOB NOT NULL
);

CREATE TABLE bundle_files (
    job_id INTEGER NOT NULL REFERENCES jobs (id),
    name TEXT NOT NULL,            -- the file's resolved name in the bundle
    blob_hash TEXT NOT NULL REFERENCES blobs (hash),
    PRIMARY KEY (job_id, name)
) WITHOUT ROWID;
CREATE INDEX bundle_files_by_blob ON bundle_files (blob_hash);

CREATE TABLE tiles (
    job_id INTEGER NOT NULL REFERENCES jobs (id),
    tile_index INTEGER NOT NULL CHECK (tile_index >= 0),
    result BLOB NOT NULL,          -- the accepted result, encoded by the caller
    accepted_ms INTEGER NOT NULL,
    PRIMARY KEY (job_id, tile_index)
);
)sql";

// Version 2: what the dashboard lists for every job without reading its tiles (progress), and
// who rendered each tile (a job's per-worker contribution).
constexpr const char* kVersion2 = R"sql(
ALTER TABLE jobs ADD COLUMN tile_count INTEGER NOT NULL DEFAULT 0;   -- 0: not known
ALTER TABLE jobs ADD COLUMN tiles_done INTEGER NOT NULL DEFAULT 0;
UPDATE jobs SET tiles_done = (SELECT count(*) FROM tiles WHERE tiles.job_id = jobs.id);
ALTER TABLE tiles ADD COLUMN worker TEXT NOT NULL DEFAULT '';
)sql";

constexpr std::array<Migration, 2> kMigrations = {{
    {1, "jobs, job_events, blobs, bundle_files, tiles", kVersion1},
    {2, "jobs.tile_count and tiles_done, tiles.worker", kVersion2},
}};

}  // namespace

std::span<const Migration> Migrations() { return kMigrations; }

int SchemaVersion() { return kMigrations.back().version; }

Expected<int> MigrateTo(SqliteConnection& connection, int target) {
    RAYFARM_CHECK(target >= 0 && target <= SchemaVersion());
    // IMMEDIATE: the write lock first, so no other connection migrates at the same time.
    RAYFARM_RETURN_IF_ERROR(connection.Execute("BEGIN IMMEDIATE"));
    const auto rollBack = [&](Status status) -> Status {
        (void)connection.Execute("ROLLBACK");
        return status;
    };
    Expected<long long> version = connection.QueryInteger("PRAGMA user_version");
    if (!version) return rollBack(version.status());
    const int from = int(*version);
    RAYFARM_CHECK(from <= SchemaVersion());
    for (const Migration& step : kMigrations) {
        if (step.version <= from || step.version > target) continue;
        Status status = connection.Execute(step.sql);
        if (!status.ok()) {
            return rollBack(Status::Error(status.message() + " (in the migration to version " +
                                          std::to_string(step.version) + ": " + step.summary +
                                          ")"));
        }
    }
    if (target > from) {
        // PRAGMAs take no bound values; these are our own integers.
        const std::string header = "PRAGMA user_version = " + std::to_string(target) +
                                   "; PRAGMA application_id = " + std::to_string(kApplicationId);
        Status status = connection.Execute(header.c_str());
        if (!status.ok()) return rollBack(status);
    }
    Status committed = connection.Execute("COMMIT");
    if (!committed.ok()) return rollBack(committed);
    return from;
}

}  // namespace rayfarm::service
