// The service's store under kill -9: a child process records accepted tiles in a loop, saying
// on a pipe which ones each call committed, and is killed at a random moment (seeded; the
// seed is printed, RAYFARM_CRASH_SEED repeats it). After each kill the store must reopen and
// hold every tile the child reported, each whole and once, and nothing else out of order. The
// next child continues where the last one stopped, as a restarted service would.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "service/job_store.h"

namespace rayfarm::service {
namespace {

// What tile `index` of the job records: its length and bytes follow from the index alone,
// so a torn or mixed-up result cannot match.
std::string ResultOf(int64_t index) {
    std::string bytes(size_t(1000 + (index * 7919) % 7000), '\0');
    uint64_t state = uint64_t(index) * 0x9e3779b97f4a7c15ull + 1;
    for (char& c : bytes) {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        c = char(state);
    }
    return bytes;
}

void WriteLine(int fd, const std::string& line) {
    const std::string text = line + "\n";
    // One write(2) of a few bytes to a pipe is atomic: a line is whole or absent.
    if (::write(fd, text.data(), text.size()) != ssize_t(text.size())) ::_exit(4);
}

// The child: records tiles from where the store stands until it is killed. Every 7th tile it
// records an earlier one again (a duplicate must be a no-op), every 50th it submits a job.
[[noreturn]] void RecordUntilKilled(const std::filesystem::path& dir, JobId job,
                                    Durability durability, int fd) {
    JobStoreOptions options;
    options.durability = durability;
    Expected<JobStore> store = JobStore::Open(dir, options);
    if (!store) ::_exit(2);
    Expected<std::vector<int64_t>> done = store->TileIndices(job);
    if (!done) ::_exit(2);
    int64_t next = done->empty() ? 0 : done->back() + 1;
    WriteLine(fd, "ready");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
        Expected<Outcome> recorded = store->RecordTile(job, next, ResultOf(next), "child");
        if (!recorded || *recorded != Outcome::kApplied) ::_exit(3);
        WriteLine(fd, "tile " + std::to_string(next));
        if (next % 7 == 3) {
            Expected<Outcome> again = store->RecordTile(job, next / 2, "a duplicate", "child");
            if (!again || *again != Outcome::kNoChange) ::_exit(3);
        }
        if (next % 50 == 0) {
            NewJob extra;
            extra.name = "submitted at tile " + std::to_string(next);
            Expected<BlobPut> blob = store->PutBlob(extra.name);
            if (!blob) ::_exit(3);
            extra.bundle = {"scene.sdl", "sdl", {{"scene.sdl", blob->hash}}};
            Expected<JobId> id = store->CreateJob(extra);
            if (!id) ::_exit(3);
            WriteLine(fd, "job " + std::to_string(*id));
        }
        ++next;
    }
    ::_exit(5);  // never killed: the parent failed to
}

std::string ReadAll(int fd) {
    std::string text;
    char buffer[4096];
    while (true) {
        const ssize_t n = ::read(fd, buffer, sizeof buffer);
        if (n <= 0) return text;
        text.append(buffer, size_t(n));
    }
}

std::string RunCommand(const std::string& command) {
    std::string output;
    FILE* pipe = ::popen(command.c_str(), "r");
    if (!pipe) return "popen failed";
    char buffer[256];
    while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
    ::pclose(pipe);
    return output;
}

class StoreCrashTest : public testing::TestWithParam<Durability> {
protected:
    void SetUp() override {
        dir_ = std::filesystem::temp_directory_path() /
               ("rayfarm-store-crash-" + std::to_string(::getpid()) + "-" +
                std::to_string(int(GetParam())));
        std::filesystem::remove_all(dir_);
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }
    std::filesystem::path dir_;
};

TEST_P(StoreCrashTest, EveryReportedTileSurvivesAKillNineWholeAndOnce) {
    const char* fixed = std::getenv("RAYFARM_CRASH_SEED");
    const unsigned seed =
        fixed ? unsigned(std::strtoul(fixed, nullptr, 10)) : std::random_device()();
    std::printf("crash test seed %u (RAYFARM_CRASH_SEED=%u repeats it)\n", seed, seed);
    RecordProperty("seed", std::to_string(seed));
    std::mt19937 random(seed);
    std::uniform_int_distribution<int> delayMs(0, 250);

    JobId job = 0;
    {
        Expected<JobStore> store = JobStore::Open(dir_);
        ASSERT_TRUE(store.ok()) << store.status().message();
        Expected<BlobPut> blob = store->PutBlob("camera {}");
        ASSERT_TRUE(blob.ok());
        NewJob first;
        first.name = "the crashed one";
        first.bundle = {"scene.sdl", "sdl", {{"scene.sdl", blob->hash}}};
        Expected<JobId> id = store->CreateJob(first);
        ASSERT_TRUE(id.ok());
        job = *id;
    }

    std::set<int64_t> reported;
    std::set<JobId> reportedJobs;
    constexpr int kRounds = 5;
    for (int round = 0; round < kRounds; ++round) {
        int fds[2];
        ASSERT_EQ(::pipe(fds), 0);
        const pid_t child = ::fork();
        ASSERT_GE(child, 0);
        if (child == 0) {
            ::close(fds[0]);
            RecordUntilKilled(dir_, job, GetParam(), fds[1]);
        }
        ::close(fds[1]);
        // Kill it once it has opened the store (the first round sometimes sooner: a kill
        // during the open must be survivable too).
        char first = 0;
        if (round > 0) {
            ASSERT_EQ(::read(fds[0], &first, 1), 1) << "the child died before 'ready'";
        }
        const int delay = delayMs(random);
        std::this_thread::sleep_for(std::chrono::milliseconds(delay));
        ::kill(child, SIGKILL);
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);
        ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
            << "the child ended by itself (exit " << WEXITSTATUS(status) << ")";
        const std::string lines = (round > 0 ? std::string(1, first) : "") + ReadAll(fds[0]);
        ::close(fds[0]);

        size_t thisRound = 0;
        std::istringstream in(lines);
        std::string line;
        while (std::getline(in, line)) {
            if (in.eof()) break;  // no newline: a line cut by the kill (cannot happen; ignore)
            if (line.rfind("tile ", 0) == 0) {
                const int64_t index = std::stoll(line.substr(5));
                EXPECT_TRUE(reported.insert(index).second) << "tile " << index << " reported twice";
                ++thisRound;
            } else if (line.rfind("job ", 0) == 0) {
                reportedJobs.insert(std::stoll(line.substr(4)));
            }
        }
        std::printf("round %d: killed after %d ms, %zu tiles reported (%zu in all)\n", round, delay,
                    thisRound, reported.size());

        Expected<JobStore> store = JobStore::Open(dir_);
        ASSERT_TRUE(store.ok()) << "round " << round << ": " << store.status().message();
        Expected<std::vector<int64_t>> indices = store->TileIndices(job);
        ASSERT_TRUE(indices.ok());
        // The child records 0, 1, 2, ... in order: what a crash leaves is a prefix holding
        // every reported tile, and at most the one tile committed but not yet reported.
        for (size_t i = 0; i < indices->size(); ++i) ASSERT_EQ((*indices)[i], int64_t(i));
        const size_t reportedCount = reported.empty() ? 0 : size_t(*reported.rbegin() + 1);
        EXPECT_EQ(reported.size(), reportedCount) << "the reported tiles have a gap";
        EXPECT_GE(indices->size(), reportedCount) << "a reported tile was lost";
        EXPECT_LE(indices->size(), reportedCount + 1);
        size_t whole = 0;
        ASSERT_TRUE(store
                        ->ForEachTile(job,
                                      [&](const AcceptedTile& tile) {
                                          if (tile.result == ResultOf(tile.index)) ++whole;
                                          return Status::Ok();
                                      })
                        .ok());
        EXPECT_EQ(whole, indices->size()) << "a tile's result is not the bytes recorded";
        Expected<std::optional<Job>> read = store->GetJob(job);
        ASSERT_TRUE(read.ok() && read->has_value());
        EXPECT_EQ((*read)->summary.tilesDone, int64_t(indices->size()));
        for (JobId id : reportedJobs) {
            Expected<std::optional<Job>> extra = store->GetJob(id);
            ASSERT_TRUE(extra.ok());
            EXPECT_TRUE(extra->has_value()) << "job " << id << " was reported but is gone";
        }
        reported.clear();
        for (int64_t index : *indices) reported.insert(index);  // the next child's start
    }

    // SQLite's own tool, reading the file with no code of ours: whole, and the same count.
    const std::string database = (dir_ / JobStore::kDatabaseFile).string();
    EXPECT_EQ(RunCommand("sqlite3 -batch '" + database + "' 'PRAGMA integrity_check' 2>&1"),
              "ok\n");
    EXPECT_EQ(RunCommand("sqlite3 -batch '" + database + "' 'SELECT count(*) FROM tiles' 2>&1"),
              std::to_string(reported.size()) + "\n");
}

INSTANTIATE_TEST_SUITE_P(Durability, StoreCrashTest,
                         testing::Values(Durability::kNormal, Durability::kFull),
                         [](const testing::TestParamInfo<Durability>& mode) {
                             return mode.param == Durability::kNormal ? "Normal" : "Full";
                         });

}  // namespace
}  // namespace rayfarm::service
