// The coordinator dies: kill -9 at several moments of a local-farm render, SIGTERM, a journal
// cut at random byte offsets, a journal of another scene or other settings. Each test runs
// `rayfarm render` as a process of its own (so it can be killed), and the resumed image must
// be the single-process image bit for bit. The local workers die with their coordinator
// (PR_SET_PDEATHSIG); every process a test starts is killed and reaped by ChildProcess.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "common/image/image.h"
#include "common/util/stopwatch.h"
#include "coordinator/journal.h"
#include "tests/farm_test_util.h"

namespace rayfarm::farmtest {
namespace {

// 96x72 in 8-pixel tiles: 108 tiles, enough moments to kill the coordinator at.
constexpr int kTiles = 12 * 9;
// Slow workers (two of them, a thread each: about 2.5 s a render), so a test can kill the
// coordinator while tiles are still out.
constexpr const char* kSlowWorkers = "--test-worker-delay-ms=40";
// Bounds: nothing here should take more than a few seconds.
constexpr double kRenderSeconds = 60;
constexpr double kJournalSeconds = 30;

std::string Rayfarm() { return std::string(RAYFARM_BIN_DIR) + "/rayfarm"; }

// The fields of /proc/PID/stat after the command's name: state, then parent pid. Empty when
// the process is gone.
std::string StatAfterName(pid_t pid) {
    const std::string stat = ReadFile("/proc/" + std::to_string(pid) + "/stat");
    const size_t name = stat.rfind(')');
    return name == std::string::npos ? "" : stat.substr(name + 2);
}

// The running children of `parent`.
std::vector<pid_t> ChildrenOf(pid_t parent) {
    std::vector<pid_t> children;
    std::error_code error;
    for (std::filesystem::directory_iterator it("/proc", error), end; !error && it != end;
         it.increment(error)) {
        const std::string name = it->path().filename().string();
        if (name.find_first_not_of("0123456789") != std::string::npos) continue;
        std::istringstream fields(StatAfterName(pid_t(std::stoi(name))));
        char state = 0;
        pid_t ppid = 0;
        if (fields >> state >> ppid && ppid == parent && state != 'Z') {
            children.push_back(pid_t(std::stoi(name)));
        }
    }
    return children;
}

// Gone, or a zombie that whoever inherited it has yet to reap: it runs no more.
bool Gone(pid_t pid) {
    const std::string stat = StatAfterName(pid);
    return stat.empty() || stat[0] == 'Z' || stat[0] == 'X';
}

class ChaosResumeTest : public testing::Test {
protected:
    static void SetUpTestSuite() {
        suiteDir_ = new TempDir();
        const std::string path = suiteDir_->path() + "/single.exr";
        ChildProcess single(Rayfarm(), RenderArgs(ScenePath(), path, {"--threads", "2"}));
        const std::optional<int> status = single.Wait(kRenderSeconds);
        ASSERT_TRUE(status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0);
        Expected<image::Image> image = image::ReadImage(path);
        ASSERT_TRUE(image.ok()) << image.status().message();
        single_ = new image::Image(std::move(*image));
    }
    static void TearDownTestSuite() {
        delete single_;
        delete suiteDir_;
    }

    static std::vector<std::string> RenderArgs(const std::string& scene, const std::string& out,
                                               const std::vector<std::string>& extra) {
        std::vector<std::string> args = {"render", scene,      "-o",     out,     "--width",
                                         "96",     "--height", "72",     "--spp", "2",
                                         "--tile", "8",        "--quiet"};
        args.insert(args.end(), extra.begin(), extra.end());
        return args;
    }
    // The farm of most tests: two local workers.
    static std::vector<std::string> LocalFarm() {
        return {"--workers", "2", "--worker-timeout", "20"};
    }
    std::vector<std::string> FarmArgs(std::vector<std::string> extra = {},
                                      const std::vector<std::string>& farm = LocalFarm()) const {
        extra.insert(extra.begin(), farm.begin(), farm.end());
        return RenderArgs(ScenePath(), Output(), extra);
    }
    std::string Output() const { return dir_.path() + "/farm.exr"; }
    std::string Journal() const { return Output() + ".rayfarm-journal"; }
    std::string Log(const std::string& name) const { return dir_.path() + "/" + name + ".log"; }

    // Records in the journal now (0 while it is not readable yet).
    int JournalledTiles() const {
        Expected<coordinator::JournalContents> contents = coordinator::ReadJournal(Journal());
        return contents.ok() ? int(contents->records.size()) : 0;
    }

    // Starts a slow farm render and returns it once `tiles` tiles are journalled.
    std::unique_ptr<ChildProcess> StartAndWaitForTiles(
        int tiles, const std::string& log, const std::vector<std::string>& farm = LocalFarm()) {
        auto render =
            std::make_unique<ChildProcess>(Rayfarm(), FarmArgs({kSlowWorkers}, farm), log);
        util::Stopwatch clock;
        while (JournalledTiles() < tiles && clock.Seconds() < kJournalSeconds && !render->Wait(0)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        EXPECT_GE(JournalledTiles(), tiles) << ReadFile(log);
        return render;
    }

    // Runs the command to its end; the wait status.
    int Run(const std::vector<std::string>& args, const std::string& log) {
        ChildProcess render(Rayfarm(), args, log);
        const std::optional<int> status = render.Wait(kRenderSeconds);
        EXPECT_TRUE(status.has_value()) << "still running after " << kRenderSeconds << " s";
        return status.value_or(-1);
    }

    // The resumed render finished with the single-process image; the tiles it reused.
    int ExpectResumedToTheSameImage(const std::string& log,
                                    const std::vector<std::string>& farm = LocalFarm()) {
        const std::string stats = dir_.path() + "/stats.json";
        const int status = Run(FarmArgs({"--resume", "--stats", stats}, farm), log);
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << ReadFile(log);
        Expected<image::Image> image = image::ReadImage(Output());
        EXPECT_TRUE(image.ok()) << image.status().message();
        if (image.ok()) {
            EXPECT_TRUE(SameBytes(*image, *single_));
        }
        EXPECT_FALSE(std::filesystem::exists(Journal())) << "the journal outlived the image";
        std::ifstream in(stats);
        const nlohmann::json json = nlohmann::json::parse(in, nullptr, false);
        EXPECT_FALSE(json.is_discarded()) << ReadFile(stats);
        return json.is_discarded() ? -1 : json["farm"].value("tiles_reused", -1);
    }

    static bool ExitedWith(int status, int code) {
        return WIFEXITED(status) && WEXITSTATUS(status) == code;
    }

    static TempDir* suiteDir_;
    static image::Image* single_;
    TempDir dir_;
};

TempDir* ChaosResumeTest::suiteDir_ = nullptr;
image::Image* ChaosResumeTest::single_ = nullptr;

TEST_F(ChaosResumeTest, KillNineAtSeveralMomentsThenResumeGivesTheSameBytes) {
    for (const int moment : {1, kTiles / 3, kTiles - 10}) {
        SCOPED_TRACE("killed after " + std::to_string(moment) + " tiles");
        {
            std::unique_ptr<ChildProcess> render = StartAndWaitForTiles(moment, Log("killed"));
            render->Signal(SIGKILL);
            ASSERT_TRUE(render->Wait(10).has_value());
        }
        const int journalled = JournalledTiles();
        ASSERT_GE(journalled, moment);
        const int reused = ExpectResumedToTheSameImage(Log("resumed"));
        EXPECT_GE(reused, journalled);  // every whole record is reused
        EXPECT_GT(reused, 0);
        EXPECT_LT(reused, kTiles);
    }
}

// A worker the coordinator did not start (one of another machine's) outlives it: it notices the
// silence, reconnects with back-off and serves the resumed render, never restarted. It is the
// only worker, so the resumed image is its tiles and the journal's.
TEST_F(ChaosResumeTest, ARemoteWorkerServesTheResumedRenderWithoutARestart) {
    const std::string endpoint = "ipc://" + dir_.path() + "/farm.ipc";
    ChildProcess worker(WorkerBinary(),
                        {"--connect", endpoint, "--threads", "1", "--test-tile-delay-ms", "40"},
                        Log("worker"));
    const std::vector<std::string> remoteOnly = {"--listen", endpoint, "--worker-timeout", "30"};
    {
        std::unique_ptr<ChildProcess> render =
            StartAndWaitForTiles(kTiles / 3, Log("killed"), remoteOnly);
        render->Signal(SIGKILL);
        ASSERT_TRUE(render->Wait(10).has_value());
    }
    ASSERT_FALSE(Gone(worker.pid())) << ReadFile(Log("worker"));
    const int reused = ExpectResumedToTheSameImage(Log("resumed"), remoteOnly);
    EXPECT_GT(reused, 0);
    EXPECT_LT(reused, kTiles) << "the worker rendered nothing for the resumed render";
    EXPECT_FALSE(Gone(worker.pid())) << "the worker exited: " << ReadFile(Log("worker"));
}

// No local worker outlives its coordinator: they die with it (PR_SET_PDEATHSIG), or else when
// it has been silent for their liveness window (--once).
TEST_F(ChaosResumeTest, KillNineOfTheCoordinatorEndsEveryLocalWorker) {
    constexpr double kWorkersGoneSeconds = 10;
    std::vector<pid_t> workers;
    {
        std::unique_ptr<ChildProcess> render = StartAndWaitForTiles(5, Log("killed"));
        workers = ChildrenOf(render->pid());
        ASSERT_EQ(workers.size(), 2u) << "the two local workers";
        render->Signal(SIGKILL);
        ASSERT_TRUE(render->Wait(10).has_value());
    }
    util::Stopwatch clock;
    auto allGone = [&] { return std::all_of(workers.begin(), workers.end(), Gone); };
    while (!allGone() && clock.Seconds() < kWorkersGoneSeconds) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_TRUE(allGone()) << "a local worker still runs " << kWorkersGoneSeconds
                           << " s after its coordinator was killed";
    std::printf("[ numbers  ] local workers gone %.2f s after the kill -9\n", clock.Seconds());
    for (pid_t pid : workers) {
        if (!Gone(pid)) kill(pid, SIGKILL);  // leave nothing behind, whatever the outcome
    }
}

TEST_F(ChaosResumeTest, AJournalCutAtRandomOffsetsNeverCrashesNorGivesAWrongImage) {
    {
        std::unique_ptr<ChildProcess> render = StartAndWaitForTiles(kTiles / 2, Log("killed"));
        render->Signal(SIGKILL);
        ASSERT_TRUE(render->Wait(10).has_value());
    }
    const std::string whole = ReadFile(Journal());
    ASSERT_GT(whole.size(), 1000u);
    std::mt19937 random(1234);  // fixed: a failure is reproducible
    std::vector<size_t> offsets = {0, 5, 12, whole.size() - 1};
    for (int i = 0; i < 4; ++i) {
        offsets.push_back(std::uniform_int_distribution<size_t>(0, whole.size() - 1)(random));
    }
    for (const size_t offset : offsets) {
        SCOPED_TRACE("journal cut at byte " + std::to_string(offset) + " of " +
                     std::to_string(whole.size()));
        std::ofstream(Journal(), std::ios::binary | std::ios::trunc) << whole.substr(0, offset);
        const std::string log = Log("cut");
        const std::string stats = dir_.path() + "/stats.json";
        const int status = Run(FarmArgs({"--resume", "--stats", stats}), log);
        ASSERT_TRUE(WIFEXITED(status)) << "the resume crashed: " << ReadFile(log);
        if (WEXITSTATUS(status) != 0) {
            // Only a journal cut inside its header may be refused, and clearly.
            EXPECT_FALSE(coordinator::ReadJournal(Journal()).ok()) << ReadFile(log);
            EXPECT_NE(ReadFile(log).find("render without --resume"), std::string::npos)
                << ReadFile(log);
            continue;
        }
        Expected<image::Image> image = image::ReadImage(Output());
        ASSERT_TRUE(image.ok()) << image.status().message();
        EXPECT_TRUE(SameBytes(*image, *single_));
        EXPECT_FALSE(std::filesystem::exists(Journal()));
    }
}

TEST_F(ChaosResumeTest, SigtermLeavesAResumableJournalAndNoPrivateFolder) {
    // The coordinator makes its private folder under TMPDIR: one of the test's own, to look
    // into afterwards.
    const std::string tmp = dir_.path() + "/tmp";
    std::filesystem::create_directory(tmp);
    const char* previous = std::getenv("TMPDIR");
    const std::string saved = previous ? previous : "";
    setenv("TMPDIR", tmp.c_str(), 1);
    std::unique_ptr<ChildProcess> render = StartAndWaitForTiles(kTiles / 4, Log("terminated"));
    if (saved.empty()) {
        unsetenv("TMPDIR");
    } else {
        setenv("TMPDIR", saved.c_str(), 1);
    }
    EXPECT_FALSE(std::filesystem::is_empty(tmp));  // the private folder, while it runs
    render->Signal(SIGTERM);
    const std::optional<int> status = render->Wait(10);
    ASSERT_TRUE(status.has_value()) << "SIGTERM did not stop the coordinator";
    EXPECT_TRUE(ExitedWith(*status, 128 + SIGTERM)) << ReadFile(Log("terminated"));
    const std::string log = ReadFile(Log("terminated"));
    EXPECT_NE(log.find("stopped by SIGTERM"), std::string::npos) << log;
    EXPECT_NE(log.find("--resume"), std::string::npos) << log;
    EXPECT_TRUE(std::filesystem::is_empty(tmp)) << "the private folder was left behind";
    EXPECT_FALSE(std::filesystem::exists(Output()));

    const int journalled = JournalledTiles();
    EXPECT_GE(journalled, kTiles / 4);
    EXPECT_GE(ExpectResumedToTheSameImage(Log("resumed")), journalled);
}

TEST_F(ChaosResumeTest, AJournalOfAnotherSceneOrOtherSettingsIsRefused) {
    {
        std::unique_ptr<ChildProcess> render = StartAndWaitForTiles(5, Log("killed"));
        render->Signal(SIGKILL);
        ASSERT_TRUE(render->Wait(10).has_value());
    }
    const std::string journal = ReadFile(Journal());

    // Other settings: one more sample per axis. A refused resume is a farm error: exit 5
    // (cli/exit_codes.h).
    std::vector<std::string> moreSamples = FarmArgs({"--resume"});
    *(std::find(moreSamples.begin(), moreSamples.end(), "--spp") + 1) = "3";
    int status = Run(moreSamples, Log("settings"));
    EXPECT_TRUE(ExitedWith(status, 5)) << ReadFile(Log("settings"));
    EXPECT_NE(ReadFile(Log("settings")).find("other render settings"), std::string::npos)
        << ReadFile(Log("settings"));

    // Another scene: the same one with a comment added, so its bytes differ.
    const std::string scene = dir_.path() + "/features.sdl";
    std::filesystem::copy_file(ScenePath(), scene);
    std::filesystem::copy_file(std::filesystem::path(ScenePath()).parent_path() / "checker.png",
                               dir_.path() + "/checker.png");
    std::ofstream(scene, std::ios::app) << "\n# changed\n";
    status = Run(RenderArgs(scene, Output(), {"--workers", "2", "--resume"}), Log("scene"));
    EXPECT_TRUE(ExitedWith(status, 5)) << ReadFile(Log("scene"));
    EXPECT_NE(ReadFile(Log("scene")).find("another scene"), std::string::npos)
        << ReadFile(Log("scene"));

    // A refused journal is left as it was, still good for the right command.
    EXPECT_EQ(ReadFile(Journal()), journal);
    EXPECT_GT(ExpectResumedToTheSameImage(Log("resumed")), 0);
}

}  // namespace
}  // namespace rayfarm::farmtest
