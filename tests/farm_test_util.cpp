#include "tests/farm_test_util.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/net/curve_key_files.h"
#include "common/render/local_renderer.h"
#include "common/scene/file_source.h"
#include "common/scene/load_world.h"
#include "common/util/check.h"
#include "common/util/stopwatch.h"

namespace rayfarm::farmtest {

std::string WorkerBinary() { return std::string(RAYFARM_BIN_DIR) + "/rayfarm-worker"; }

std::string ScenePath() {
    return std::string(RAYFARM_SOURCE_DIR) + "/tests/data/farm/features.sdl";
}

render::World LoadWorld(const std::string& path) {
    scene::DiskFileSource files;
    Expected<scene::LoadedWorld> loaded =
        scene::LoadWorld(path, scene::FormatFromPath(path), files);
    if (!loaded.ok()) std::fprintf(stderr, "%s\n", loaded.status().message().c_str());
    RAYFARM_CHECK(loaded.ok());
    return std::move(loaded->world);
}

render::RenderSettings SmallSettings(int tileSize) {
    render::RenderSettings s;
    s.width = 96;
    s.height = 72;
    s.samplesPerAxis = 2;
    s.maxDepth = 6;
    s.lightSamples = 2;
    s.seed = 7;
    s.tileSize = tileSize;
    return s;
}

// Each is built once, on first use, and never destroyed, so no test depends on the order
// of destruction at exit.
const render::World& TestWorld() {
    static const render::World* world = new render::World(LoadWorld(ScenePath()));
    return *world;
}

const farm::SceneBundle& TestBundle() {
    static const farm::SceneBundle* bundle = [] {
        Expected<farm::SceneBundle> read =
            farm::BundleFromDisk(ScenePath(), scene::SceneFormat::kSdl);
        if (!read.ok()) std::fprintf(stderr, "%s\n", read.status().message().c_str());
        RAYFARM_CHECK(read.ok());
        return new farm::SceneBundle(std::move(*read));
    }();
    return *bundle;
}

const image::Image& LocalImage() {
    static const image::Image* image =
        new image::Image(render::RenderLocal(TestWorld(), SmallSettings(8), 2).image);
    return *image;
}

coordinator::FarmOptions TestOptions() {
    coordinator::FarmOptions o;
    o.workerBinary = WorkerBinary();
    o.heartbeatSeconds = 0.1;
    o.deadAfterSeconds = 1.0;
    o.workerTimeoutSeconds = 10;
    o.progressBar = false;
    return o;
}

bool SameBytes(const image::Image& a, const image::Image& b) {
    return a.width == b.width && a.height == b.height && a.pixels.size() == b.pixels.size() &&
           std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Color)) == 0;
}

TempDir::TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "farm-test-XXXXXX").string();
    RAYFARM_CHECK(mkdtemp(pattern.data()) != nullptr);
    path_ = pattern;
}

TempDir::~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
}

KeyFolder::KeyFolder() {
    std::filesystem::create_directory(AllowList());
    Expected<net::WrittenKeyPair> coordinator = net::WriteNewKeyPair(Path("coordinator"));
    if (!coordinator.ok()) std::fprintf(stderr, "%s\n", coordinator.status().message().c_str());
    RAYFARM_CHECK(coordinator.ok());
    coordinatorKey_ = coordinator->publicKey;
}

void KeyFolder::MakeWorkerKey(const std::string& name, bool allowed) const {
    Expected<net::WrittenKeyPair> written = net::WriteNewKeyPair(Path(name));
    if (!written.ok()) std::fprintf(stderr, "%s\n", written.status().message().c_str());
    RAYFARM_CHECK(written.ok());
    if (allowed) std::filesystem::copy_file(Path(name + ".pub"), AllowList() + "/" + name + ".pub");
}

ChildProcess::ChildProcess(const std::string& binary, const std::vector<std::string>& args,
                           const std::string& stderrPath) {
    std::vector<std::string> strings = {binary};
    strings.insert(strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& s : strings) argv.push_back(s.data());
    argv.push_back(nullptr);
    int errFd = -1;
    if (!stderrPath.empty()) {
        errFd = open(stderrPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        RAYFARM_CHECK(errFd >= 0);
    }
    pid_ = fork();
    RAYFARM_CHECK(pid_ >= 0);
    if (pid_ == 0) {
        if (errFd >= 0) dup2(errFd, 2);
        execv(argv[0], argv.data());
        _exit(127);
    }
    if (errFd >= 0) close(errFd);
}

ChildProcess::~ChildProcess() {
    if (status_ || pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
}

void ChildProcess::Signal(int signal) const {
    if (!status_) kill(pid_, signal);
}

std::optional<int> ChildProcess::Wait(double seconds) {
    util::Stopwatch clock;
    while (!status_) {
        int status = 0;
        if (waitpid(pid_, &status, WNOHANG) == pid_) {
            status_ = status;
            break;
        }
        if (clock.Seconds() >= seconds) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return status_;
}

std::string ReadFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream content;
    content << in.rdbuf();
    return content.str();
}

std::unique_ptr<ChildProcess> StartWorker(const std::string& endpoint,
                                          std::vector<std::string> extra,
                                          const std::string& logLevel,
                                          const std::string& stderrPath) {
    std::vector<std::string> args = {"--connect", endpoint,      "--threads",
                                     "1",         "--log-level", logLevel};
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<ChildProcess>(WorkerBinary(), args, stderrPath);
}

const coordinator::WorkerStats* FindWorker(const coordinator::FarmOutput& out, int pid) {
    for (const coordinator::WorkerStats& w : out.workers) {
        if (w.pid == pid) return &w;
    }
    return nullptr;
}

}  // namespace rayfarm::farmtest
