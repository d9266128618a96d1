#include "service/job_store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "service/blob_hash.h"
#include "service/sqlite_connection.h"
#include "service/store_test_util.h"

namespace rayfarm::service {
namespace {

using testing_util::StoreTest;

class JobStoreTest : public StoreTest {
protected:
    // A clock that moves only when told, so the history's times are checked exactly.
    JobStoreOptions FakeClock() {
        JobStoreOptions options;
        options.nowMs = [this] { return now_.load(); };
        return options;
    }
    std::atomic<int64_t> now_{1'700'000'000'000};
};

TEST_F(JobStoreTest, AJobReadsBackAfterTheStoreIsReopened) {
    NewJob job;
    JobId id = 0;
    {
        JobStore store = OpenOrDie(FakeClock());
        EXPECT_EQ(store.path(), DatabasePath());
        job = SceneJob(store, "Robert'); DROP TABLE jobs;--");  // bound, never spliced
        const std::string texture(3000, '\xff');
        Expected<BlobPut> put = store.PutBlob(texture);
        ASSERT_TRUE(put.ok());
        job.bundle.files.push_back({"textures/wood.png", put->hash});
        job.priority = -3;
        id = CreateOrDie(store, job);
    }
    EXPECT_EQ(std::filesystem::status(dir_).permissions() & std::filesystem::perms::all,
              std::filesystem::perms::owner_all);
    JobStore store = OpenOrDie();
    Expected<std::optional<Job>> read = store.GetJob(id);
    ASSERT_TRUE(read.ok()) << read.status().message();
    ASSERT_TRUE(read->has_value());
    const Job& stored = **read;
    EXPECT_EQ(stored.summary.id, id);
    EXPECT_EQ(stored.summary.name, job.name);
    EXPECT_EQ(stored.summary.owner, "alice");
    EXPECT_EQ(stored.summary.state, JobState::kQueued);
    EXPECT_EQ(stored.summary.priority, -3);
    EXPECT_EQ(stored.summary.createdMs, now_.load());
    EXPECT_EQ(stored.summary.tileCount, 16);
    EXPECT_EQ(stored.summary.tilesDone, 0);
    EXPECT_EQ(stored.settings, job.settings);  // bytes, zero byte included
    std::sort(job.bundle.files.begin(), job.bundle.files.end(),
              [](const BundleFile& a, const BundleFile& b) { return a.name < b.name; });
    EXPECT_EQ(stored.bundle, job.bundle);
    Expected<std::optional<Job>> unknown = store.GetJob(id + 1);
    ASSERT_TRUE(unknown.ok());
    EXPECT_FALSE(unknown->has_value());
}

TEST_F(JobStoreTest, ASecondStoreOnTheSameFolderIsRefusedWhileTheFirstIsOpen) {
    {
        JobStore first = OpenOrDie();
        Expected<JobStore> second = JobStore::Open(dir_);
        ASSERT_FALSE(second.ok());
        EXPECT_NE(second.status().message().find("in use by another rayfarm service"),
                  std::string::npos)
            << second.status().message();
    }
    EXPECT_TRUE(JobStore::Open(dir_).ok());
}

TEST_F(JobStoreTest, StateChangesFollowTheGraphAndEveryOneIsInTheHistory) {
    JobStore store = OpenOrDie(FakeClock());
    const int64_t created = now_.load();
    const JobId id = CreateOrDie(store, SceneJob(store, "a"));
    const auto set = [&](JobState to, std::string_view reason = {}) {
        now_ += 1000;
        Expected<Outcome> outcome = store.SetState(id, to, reason);
        EXPECT_TRUE(outcome.ok()) << outcome.status().message();
        return outcome.ok() ? *outcome : Outcome::kRefused;
    };
    EXPECT_EQ(set(JobState::kDone), Outcome::kRefused);  // queued never jumps to done
    EXPECT_EQ(set(JobState::kRunning, "first tile dealt"), Outcome::kApplied);
    EXPECT_EQ(set(JobState::kRunning), Outcome::kNoChange);
    EXPECT_EQ(set(JobState::kPaused, "paused by alice"), Outcome::kApplied);
    EXPECT_EQ(set(JobState::kRunning), Outcome::kRefused);  // resume goes through queued
    EXPECT_EQ(set(JobState::kQueued, "resumed by alice"), Outcome::kApplied);
    EXPECT_EQ(set(JobState::kRunning), Outcome::kApplied);
    EXPECT_EQ(set(JobState::kDone, "image written"), Outcome::kApplied);
    EXPECT_EQ(set(JobState::kCanceled), Outcome::kRefused);  // final
    EXPECT_EQ(set(JobState::kQueued), Outcome::kRefused);

    Expected<std::vector<StateChange>> history = store.History(id);
    ASSERT_TRUE(history.ok());
    ASSERT_EQ(history->size(), 6u);
    const std::vector<std::pair<std::optional<JobState>, JobState>> moves = {
        {std::nullopt, JobState::kQueued},       {JobState::kQueued, JobState::kRunning},
        {JobState::kRunning, JobState::kPaused}, {JobState::kPaused, JobState::kQueued},
        {JobState::kQueued, JobState::kRunning}, {JobState::kRunning, JobState::kDone}};
    for (size_t i = 0; i < moves.size(); ++i) {
        EXPECT_EQ((*history)[i].from, moves[i].first) << i;
        EXPECT_EQ((*history)[i].to, moves[i].second) << i;
    }
    EXPECT_EQ((*history)[0].atMs, created);
    EXPECT_EQ((*history)[0].reason, "created");
    EXPECT_EQ((*history)[2].reason, "paused by alice");
    EXPECT_EQ((*history)[5].atMs, created + 8000);  // the 8th call, the 6th change
    EXPECT_TRUE(
        std::is_sorted(history->begin(), history->end(),
                       [](const StateChange& a, const StateChange& b) { return a.atMs < b.atMs; }));

    Expected<Outcome> unknown = store.SetState(id + 7, JobState::kRunning);
    ASSERT_TRUE(unknown.ok());
    EXPECT_EQ(*unknown, Outcome::kUnknownJob);
    Expected<std::vector<StateChange>> none = store.History(id + 7);
    ASSERT_TRUE(none.ok());
    EXPECT_TRUE(none->empty());
}

TEST_F(JobStoreTest, CancelWorksFromEveryUnfinishedState) {
    JobStore store = OpenOrDie();
    for (JobState before : {JobState::kQueued, JobState::kRunning, JobState::kPaused}) {
        const JobId id = CreateOrDie(store, SceneJob(store, "c"));
        if (before != JobState::kQueued) {
            ASSERT_EQ(*store.SetState(id, JobState::kRunning), Outcome::kApplied);
        }
        if (before == JobState::kPaused) {
            ASSERT_EQ(*store.SetState(id, JobState::kPaused), Outcome::kApplied);
        }
        EXPECT_EQ(*store.SetState(id, JobState::kCanceled, "canceled by bob"), Outcome::kApplied);
        EXPECT_EQ((*store.GetJob(id))->summary.state, JobState::kCanceled);
    }
}

TEST_F(JobStoreTest, TheHistoryCannotBeRewritten) {
    JobId id = 0;
    {
        JobStore store = OpenOrDie();
        id = CreateOrDie(store, SceneJob(store, "h"));
    }
    Expected<SqliteConnection> raw = SqliteConnection::Open(DatabasePath(), SQLITE_OPEN_READWRITE);
    ASSERT_TRUE(raw.ok());
    Status update = raw->Execute("UPDATE job_events SET to_state = 'done'");
    EXPECT_NE(update.message().find("append-only"), std::string::npos) << update.message();
    Status erase = raw->Execute("DELETE FROM job_events");
    EXPECT_NE(erase.message().find("append-only"), std::string::npos) << erase.message();
    EXPECT_EQ(*raw->QueryInteger("SELECT count(*) FROM job_events"), 1);
    (void)id;
}

TEST_F(JobStoreTest, PriorityChangesUntilTheJobIsFinished) {
    JobStore store = OpenOrDie();
    const JobId id = CreateOrDie(store, SceneJob(store, "p"));
    EXPECT_EQ(*store.SetPriority(id, 5), Outcome::kApplied);
    EXPECT_EQ(*store.SetPriority(id, 5), Outcome::kNoChange);
    EXPECT_EQ((*store.GetJob(id))->summary.priority, 5);
    EXPECT_EQ(*store.SetPriority(id + 1, 5), Outcome::kUnknownJob);
    ASSERT_EQ(*store.SetState(id, JobState::kCanceled), Outcome::kApplied);
    EXPECT_EQ(*store.SetPriority(id, 9), Outcome::kRefused);
    EXPECT_EQ((*store.GetJob(id))->summary.priority, 5);
}

TEST_F(JobStoreTest, ATileIsRecordedOnceAndTheFirstResultStays) {
    JobStore store = OpenOrDie();
    const JobId id = CreateOrDie(store, SceneJob(store, "t", 4));
    const std::string first("result\0of tile 2", 16);
    EXPECT_EQ(*store.RecordTile(id, 2, first, "worker-a"), Outcome::kApplied);
    EXPECT_EQ(*store.RecordTile(id, 2, "another result", "worker-b"), Outcome::kNoChange);
    EXPECT_EQ(*store.RecordTile(id, 0, "", "worker-b"), Outcome::kApplied);  // empty is bytes
    EXPECT_EQ(*store.RecordTile(id, 4, "x"), Outcome::kRefused);             // not below tileCount
    EXPECT_EQ(*store.RecordTile(id, -1, "x"), Outcome::kRefused);
    EXPECT_EQ(*store.RecordTile(id + 1, 0, "x"), Outcome::kUnknownJob);
    EXPECT_EQ((*store.GetJob(id))->summary.tilesDone, 2);
    EXPECT_EQ(*store.TileIndices(id), (std::vector<int64_t>{0, 2}));

    std::vector<AcceptedTile> tiles;
    ASSERT_TRUE(store
                    .ForEachTile(id,
                                 [&](const AcceptedTile& tile) {
                                     tiles.push_back(tile);
                                     return Status::Ok();
                                 })
                    .ok());
    ASSERT_EQ(tiles.size(), 2u);
    EXPECT_EQ(tiles[0].index, 0);
    EXPECT_EQ(tiles[0].result, "");
    EXPECT_EQ(tiles[1].index, 2);
    EXPECT_EQ(tiles[1].result, first);
    EXPECT_EQ(tiles[1].worker, "worker-a");

    int visited = 0;
    Status stopped = store.ForEachTile(id, [&](const AcceptedTile&) {
        ++visited;
        return Status::Error("enough");
    });
    EXPECT_EQ(stopped.message(), "enough");
    EXPECT_EQ(visited, 1);
}

TEST_F(JobStoreTest, APausedJobKeepsItsTilesAndAFinishedOneTakesNoMore) {
    JobStore store = OpenOrDie();
    const JobId id = CreateOrDie(store, SceneJob(store, "t", 0));  // tile count not known
    ASSERT_EQ(*store.SetState(id, JobState::kRunning), Outcome::kApplied);
    EXPECT_EQ(*store.RecordTile(id, 100, "a"), Outcome::kApplied);
    ASSERT_EQ(*store.SetState(id, JobState::kPaused), Outcome::kApplied);
    EXPECT_EQ(*store.RecordTile(id, 101, "b"), Outcome::kApplied);  // was in flight
    ASSERT_EQ(*store.SetState(id, JobState::kCanceled), Outcome::kApplied);
    EXPECT_EQ(*store.RecordTile(id, 102, "c"), Outcome::kRefused);
    EXPECT_EQ(*store.TileIndices(id), (std::vector<int64_t>{100, 101}));
}

TEST_F(JobStoreTest, ADiscardedTileCanBeRecordedAgain) {
    JobStore store = OpenOrDie();
    const JobId id = CreateOrDie(store, SceneJob(store, "v"));
    ASSERT_EQ(*store.RecordTile(id, 3, "a lie"), Outcome::kApplied);
    EXPECT_EQ(*store.DiscardTile(id, 3), Outcome::kApplied);
    EXPECT_EQ(*store.DiscardTile(id, 3), Outcome::kNoChange);
    EXPECT_EQ((*store.GetJob(id))->summary.tilesDone, 0);
    EXPECT_EQ(*store.RecordTile(id, 3, "the truth"), Outcome::kApplied);
    std::string result;
    ASSERT_TRUE(store
                    .ForEachTile(id,
                                 [&](const AcceptedTile& tile) {
                                     result = tile.result;
                                     return Status::Ok();
                                 })
                    .ok());
    EXPECT_EQ(result, "the truth");
    EXPECT_EQ(*store.DiscardTile(id + 1, 3), Outcome::kUnknownJob);
}

TEST_F(JobStoreTest, ABlobIsStoredOnceByItsContent) {
    JobStore store = OpenOrDie();
    const std::string bytes(100000, 'm');
    Expected<BlobPut> first = store.PutBlob(bytes);
    Expected<BlobPut> second = store.PutBlob(bytes);
    ASSERT_TRUE(first.ok() && second.ok());
    EXPECT_TRUE(first->stored);
    EXPECT_FALSE(second->stored);
    EXPECT_EQ(first->hash, BlobHash(bytes));
    EXPECT_EQ(second->hash, first->hash);
    EXPECT_EQ(*store.BlobCount(), 1);
    EXPECT_EQ(*store.GetBlob(first->hash), bytes);
    EXPECT_EQ(*store.GetBlob(BlobHash("never stored")), std::nullopt);

    // Two jobs sharing an asset store it once.
    NewJob a = SceneJob(store, "a");
    NewJob b = SceneJob(store, "b");
    a.bundle.files.push_back({"mesh.obj", first->hash});
    b.bundle.files.push_back({"mesh.obj", first->hash});
    CreateOrDie(store, a);
    CreateOrDie(store, b);
    EXPECT_EQ(*store.BlobCount(), 3);  // the mesh and two scene files

    const std::vector<std::string> asked = {BlobHash("absent"), first->hash, "not a hash"};
    EXPECT_EQ(*store.MissingBlobs(asked),
              (std::vector<std::string>{BlobHash("absent"), "not a hash"}));
}

TEST_F(JobStoreTest, ABundleMustNameStoredBlobsAndItsMainFile) {
    JobStore store = OpenOrDie();
    NewJob job = SceneJob(store, "broken");
    job.bundle.files.push_back({"textures/a.png", BlobHash("never uploaded")});
    job.bundle.files.push_back({"textures/b.png", BlobHash("nor this")});
    Expected<JobId> missing = store.CreateJob(job);
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.status().message().find("textures/a.png"), std::string::npos);
    EXPECT_NE(missing.status().message().find("textures/b.png"), std::string::npos)
        << missing.status().message();

    NewJob twice = SceneJob(store, "twice");
    twice.bundle.files.push_back(twice.bundle.files.front());
    EXPECT_FALSE(store.CreateJob(twice).ok());
    NewJob noMain = SceneJob(store, "no main");
    noMain.bundle.mainFile = "other.sdl";
    EXPECT_FALSE(store.CreateJob(noMain).ok());

    // Nothing of the refused jobs was stored.
    Expected<JobPage> page = store.ListJobs({});
    ASSERT_TRUE(page.ok());
    EXPECT_TRUE(page->jobs.empty());
}

// Paging through jobs while another thread submits more: every job that existed when paging
// began is seen exactly once and in order, in both orders.
TEST_F(JobStoreTest, PagesAreStableWhileJobsAreSubmitted) {
    JobStore store = OpenOrDie();
    std::vector<JobId> before;
    for (int i = 0; i < 250; ++i) before.push_back(CreateOrDie(store, SceneJob(store, "j")));
    for (JobOrder order : {JobOrder::kOldestFirst, JobOrder::kNewestFirst}) {
        std::atomic<bool> stop{false};
        std::thread submitter([&] {
            while (!stop) {
                Expected<JobId> id = store.CreateJob(SceneJob(store, "late"));
                ASSERT_TRUE(id.ok());
            }
        });
        std::vector<JobId> seen;
        JobQuery query;
        query.limit = 40;
        query.order = order;
        for (int pages = 0; pages < 1000; ++pages) {
            Expected<JobPage> page = store.ListJobs(query);
            ASSERT_TRUE(page.ok()) << page.status().message();
            for (const JobSummary& job : page->jobs) seen.push_back(job.id);
            if (!page->next) break;
            query.after = page->next;
            // kOldestFirst runs into the new jobs; stop once past the old ones.
            if (order == JobOrder::kOldestFirst && *query.after >= before.back()) break;
        }
        stop = true;
        submitter.join();
        std::set<JobId> unique(seen.begin(), seen.end());
        EXPECT_EQ(unique.size(), seen.size()) << "a job listed twice";
        std::vector<JobId> old;
        for (JobId id : seen) {
            if (id <= before.back()) old.push_back(id);
        }
        std::vector<JobId> expected = before;
        if (order == JobOrder::kNewestFirst) std::reverse(expected.begin(), expected.end());
        EXPECT_EQ(old, expected);
        EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end(), [&](JobId a, JobId b) {
            return order == JobOrder::kOldestFirst ? a < b : a > b;
        }));
    }
}

TEST_F(JobStoreTest, PagesFilterByStateAndRefuseSillyLimits) {
    JobStore store = OpenOrDie();
    std::vector<JobId> running;
    for (int i = 0; i < 30; ++i) {
        const JobId id = CreateOrDie(store, SceneJob(store, "s"));
        if (i % 3 == 0) {
            ASSERT_EQ(*store.SetState(id, JobState::kRunning), Outcome::kApplied);
            running.push_back(id);
        }
    }
    JobQuery query;
    query.state = JobState::kRunning;
    query.limit = 4;
    std::vector<JobId> seen;
    while (true) {
        Expected<JobPage> page = store.ListJobs(query);
        ASSERT_TRUE(page.ok());
        for (const JobSummary& job : page->jobs) {
            EXPECT_EQ(job.state, JobState::kRunning);
            seen.push_back(job.id);
        }
        if (!page->next) break;
        query.after = page->next;
    }
    EXPECT_EQ(seen, running);
    Expected<std::vector<JobSummary>> byState = store.JobsInState(JobState::kRunning);
    ASSERT_TRUE(byState.ok());
    EXPECT_EQ(byState->size(), running.size());

    for (int limit : {0, -1, kMaxJobsPerPage + 1}) {
        JobQuery silly;
        silly.limit = limit;
        EXPECT_FALSE(store.ListJobs(silly).ok()) << limit;
    }
}

TEST_F(JobStoreTest, RunnableJobsComeByPriorityThenAgeAndCountsByState) {
    JobStore store = OpenOrDie();
    const JobId low = CreateOrDie(store, SceneJob(store, "low"));
    NewJob urgent = SceneJob(store, "urgent");
    urgent.priority = 10;
    const JobId high = CreateOrDie(store, urgent);
    const JobId lowToo = CreateOrDie(store, SceneJob(store, "low too"));
    const JobId paused = CreateOrDie(store, SceneJob(store, "paused"));
    ASSERT_EQ(*store.SetState(paused, JobState::kPaused), Outcome::kApplied);
    ASSERT_EQ(*store.SetState(lowToo, JobState::kRunning), Outcome::kApplied);
    Expected<std::vector<JobSummary>> runnable = store.RunnableJobs();
    ASSERT_TRUE(runnable.ok());
    std::vector<JobId> order;
    for (const JobSummary& job : *runnable) order.push_back(job.id);
    EXPECT_EQ(order, (std::vector<JobId>{high, low, lowToo}));
    Expected<std::map<JobState, int64_t>> counts = store.CountJobsByState();
    ASSERT_TRUE(counts.ok());
    EXPECT_EQ(*counts,
              (std::map<JobState, int64_t>{
                  {JobState::kQueued, 2}, {JobState::kRunning, 1}, {JobState::kPaused, 1}}));
}

TEST_F(JobStoreTest, AnInMemoryStoreWorksTheSameAndLeavesNoFile) {
    Expected<JobStore> store = JobStore::OpenInMemory();
    ASSERT_TRUE(store.ok()) << store.status().message();
    EXPECT_EQ(store->path(), "");
    const JobId id = CreateOrDie(*store, SceneJob(*store, "m"));
    EXPECT_EQ(*store->RecordTile(id, 1, "r"), Outcome::kApplied);
    EXPECT_EQ(*store->RecordTile(id, 1, "r"), Outcome::kNoChange);
    EXPECT_FALSE(std::filesystem::exists(dir_));
}

}  // namespace
}  // namespace rayfarm::service
