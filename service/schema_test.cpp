#include "service/schema.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <random>
#include <string>

#include "service/blob_hash.h"
#include "service/job_store.h"
#include "service/sqlite_connection.h"
#include "service/store_test_util.h"

namespace rayfarm::service {
namespace {

using testing_util::StoreTest;

class SchemaTest : public StoreTest {
protected:
    SqliteConnection RawOrDie() {
        std::filesystem::create_directories(dir_);
        Expected<SqliteConnection> raw =
            SqliteConnection::Open(DatabasePath(), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
        RAYFARM_CHECK(raw.ok());
        return std::move(*raw);
    }

    // Opening must fail with a message holding `expected` and the file's path, and leave
    // the file's bytes as they were.
    void ExpectRefused(const std::string& expected) {
        const std::string bytes = ReadBytes(DatabasePath());
        Expected<JobStore> store = JobStore::Open(dir_);
        ASSERT_FALSE(store.ok()) << "opened a file it should refuse (" << expected << ")";
        const std::string& message = store.status().message();
        EXPECT_NE(message.find(expected), std::string::npos) << message;
        EXPECT_NE(message.find(DatabasePath()), std::string::npos) << message;
        EXPECT_EQ(ReadBytes(DatabasePath()), bytes) << "a refused file was written to";
    }

    // A store with enough in it to span many pages, closed (checkpointed into the file).
    void FillAndClose() {
        JobStore store = OpenOrDie();
        for (int j = 0; j < 20; ++j) {
            const JobId id = CreateOrDie(store, SceneJob(store, "job " + std::to_string(j), 64));
            for (int t = 0; t < 8; ++t) {
                ASSERT_EQ(*store.RecordTile(id, t, std::string(3000, char('a' + t))),
                          Outcome::kApplied);
            }
        }
    }
};

TEST_F(SchemaTest, TheVersionsCountUpFromOne) {
    int expected = 1;
    for (const Migration& step : Migrations()) EXPECT_EQ(step.version, expected++);
    EXPECT_EQ(SchemaVersion(), int(Migrations().size()));
    EXPECT_EQ(JobStore::SchemaVersion(), SchemaVersion());
}

TEST_F(SchemaTest, ANewStoreAndAnEmptyFileGetTheCurrentVersion) {
    for (bool emptyFileFirst : {false, true}) {
        std::filesystem::remove_all(dir_);
        if (emptyFileFirst) {
            std::filesystem::create_directories(dir_);
            WriteBytes(DatabasePath(), "");
        }
        { JobStore store = OpenOrDie(); }
        SqliteConnection raw = RawOrDie();
        EXPECT_EQ(*raw.QueryInteger("PRAGMA user_version"), SchemaVersion());
        EXPECT_EQ(*raw.QueryInteger("PRAGMA application_id"), kApplicationId);
        EXPECT_EQ(raw.QueryTexts("PRAGMA journal_mode")->front(), "wal");
    }
}

// A database as each older version left it, with a job, a blob, its bundle, two tiles and the
// history: opening it migrates it to the current version and keeps every row, with the
// columns a later version added filled in for the old rows.
TEST_F(SchemaTest, EveryOlderVersionMigratesAndKeepsItsData) {
    const std::string hash = BlobHash("camera {}");
    for (int version = 1; version < SchemaVersion(); ++version) {
        SCOPED_TRACE("from version " + std::to_string(version));
        std::filesystem::remove_all(dir_);
        {
            SqliteConnection raw = RawOrDie();
            ASSERT_TRUE(MigrateTo(raw, version).ok());
            ASSERT_EQ(*raw.QueryInteger("PRAGMA user_version"), version);
            // Version 1's columns: every later version keeps them.
            const std::string rows =
                "INSERT INTO blobs VALUES ('" + hash +
                "', 9, 'camera {}');"
                "INSERT INTO jobs (name, owner, state, priority, settings, bundle_main, "
                "  bundle_format, created_ms) VALUES ('old', 'bob', 'running', 2, x'0001', "
                "  'scene.sdl', 'sdl', 1000);"
                "INSERT INTO bundle_files VALUES (1, 'scene.sdl', '" +
                hash +
                "');"
                "INSERT INTO job_events (job_id, at_ms, from_state, to_state, reason) VALUES "
                "  (1, 1000, NULL, 'queued', 'created'), (1, 2000, 'queued', 'running', '');"
                "INSERT INTO tiles (job_id, tile_index, result, accepted_ms) VALUES "
                "  (1, 0, x'aa', 3000), (1, 5, x'bb', 3001);";
            ASSERT_TRUE(raw.Execute(rows.c_str()).ok());
        }
        JobStore store = OpenOrDie();
        Expected<std::optional<Job>> job = store.GetJob(1);
        ASSERT_TRUE(job.ok() && job->has_value());
        EXPECT_EQ((*job)->summary.name, "old");
        EXPECT_EQ((*job)->summary.state, JobState::kRunning);
        EXPECT_EQ((*job)->settings, std::string("\0\1", 2));
        EXPECT_EQ((*job)->bundle.files, (std::vector<BundleFile>{{"scene.sdl", hash}}));
        EXPECT_EQ((*job)->summary.tilesDone, 2);  // version 2's backfill
        EXPECT_EQ((*job)->summary.tileCount, 0);
        EXPECT_EQ(*store.TileIndices(1), (std::vector<int64_t>{0, 5}));
        EXPECT_EQ(store.History(1)->size(), 2u);
        EXPECT_EQ(*store.RecordTile(1, 5, "again"), Outcome::kNoChange);
        EXPECT_EQ(*store.RecordTile(1, 6, "new", "w"), Outcome::kApplied);
    }
}

// A step that fails leaves the database at the version it had, with nothing of the steps
// before it in the same run.
TEST_F(SchemaTest, AFailedMigrationLeavesTheOldVersionWhole) {
    SqliteConnection raw = RawOrDie();
    ASSERT_TRUE(raw.Execute("CREATE TABLE blobs (x)").ok());  // version 1 will collide
    Expected<int> migrated = MigrateTo(raw, SchemaVersion());
    ASSERT_FALSE(migrated.ok());
    EXPECT_NE(migrated.status().message().find("migration to version 1"), std::string::npos)
        << migrated.status().message();
    EXPECT_EQ(*raw.QueryInteger("PRAGMA user_version"), 0);
    EXPECT_EQ(*raw.QueryInteger("SELECT count(*) FROM sqlite_schema WHERE name = 'jobs'"), 0);
}

TEST_F(SchemaTest, ANewerVersionIsRefusedNamingBothVersions) {
    { JobStore store = OpenOrDie(); }
    {
        SqliteConnection raw = RawOrDie();
        const std::string newer = "PRAGMA user_version = " + std::to_string(SchemaVersion() + 5);
        ASSERT_TRUE(raw.Execute(newer.c_str()).ok());
    }
    ExpectRefused("schema version is " + std::to_string(SchemaVersion() + 5) +
                  ", this build knows versions up to " + std::to_string(SchemaVersion()));
}

TEST_F(SchemaTest, AnotherProgramsDatabaseIsRefused) {
    {
        SqliteConnection raw = RawOrDie();
        ASSERT_TRUE(raw.Execute("CREATE TABLE photos (id INTEGER PRIMARY KEY)").ok());
    }
    ExpectRefused("another program");
}

TEST_F(SchemaTest, AFileThatIsNotADatabaseIsRefusedAndLeftAlone) {
    std::filesystem::create_directories(dir_);
    std::mt19937 random(7);
    std::string garbage(8192, '\0');
    for (char& c : garbage) c = char(random());
    WriteBytes(DatabasePath(), garbage);
    ExpectRefused("not an SQLite database");
    WriteBytes(DatabasePath(), "rayfarm state, honestly\n");
    ExpectRefused("not an SQLite database");
}

// A header that is SQLite's but pages that are garbage: SQLite's own check must catch it.
TEST_F(SchemaTest, AHeaderFollowedByGarbageIsRefused) {
    FillAndClose();
    std::string bytes = ReadBytes(DatabasePath());
    std::mt19937 random(11);
    for (size_t i = 100; i < bytes.size(); ++i) bytes[i] = char(random());
    WriteBytes(DatabasePath(), bytes);
    ExpectRefused("refusing");
}

TEST_F(SchemaTest, ATruncatedFileIsRefusedAtEveryCut) {
    FillAndClose();
    const std::string whole = ReadBytes(DatabasePath());
    ASSERT_GT(whole.size(), 40000u);
    for (size_t cut : {size_t(10), size_t(99), size_t(100), size_t(4096), whole.size() / 2,
                       whole.size() - 4096, whole.size() - 1}) {
        SCOPED_TRACE("cut at " + std::to_string(cut));
        WriteBytes(DatabasePath(), whole.substr(0, cut));
        ExpectRefused(cut < 16 ? "not an SQLite database" : "truncated");
    }
}

// One b-tree page's header overwritten: the file is the right length with the right header,
// and PRAGMA quick_check is what finds it.
TEST_F(SchemaTest, AFileFailingQuickCheckIsRefused) {
    FillAndClose();
    long long rootPage = 0;
    long long pageSize = 0;
    {
        SqliteConnection raw = RawOrDie();
        rootPage = *raw.QueryInteger("SELECT rootpage FROM sqlite_schema WHERE name = 'jobs'");
        pageSize = *raw.QueryInteger("PRAGMA page_size");
    }
    std::string bytes = ReadBytes(DatabasePath());
    const size_t offset = size_t((rootPage - 1) * pageSize);
    ASSERT_LT(offset + 8, bytes.size());
    for (size_t i = 0; i < 8; ++i) bytes[offset + i] = '\x7f';
    WriteBytes(DatabasePath(), bytes);
    ExpectRefused("quick_check");
}

TEST_F(SchemaTest, RowsNamingMissingRowsAreRefused) {
    FillAndClose();
    {
        SqliteConnection raw = RawOrDie();  // foreign keys are off on a raw connection
        ASSERT_TRUE(raw.Execute("INSERT INTO tiles (job_id, tile_index, result, accepted_ms) "
                                "VALUES (999, 0, x'00', 0)")
                        .ok());
    }
    ExpectRefused("name rows that do not exist");
}

}  // namespace
}  // namespace rayfarm::service
