#pragma once

#include <sys/types.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/farm/bundle.h"
#include "common/image/image.h"
#include "common/net/curve_key.h"
#include "common/render/settings.h"
#include "common/render/world.h"
#include "coordinator/farm.h"

namespace rayfarm::farmtest {

// Where the build put rayfarm-worker, and the farm tests' scene.
std::string WorkerBinary();
std::string ScenePath();  // tests/data/farm/features.sdl

// The scene's World, loaded as `rayfarm render` without --workers does.
render::World LoadWorld(const std::string& path);

// Small, fast settings for the scene (96x72, 2x2 samples).
render::RenderSettings SmallSettings(int tileSize);

// The scene at ScenePath(), read on first use and kept until the test program ends: its
// World, its bundle (what a farm ships), and its single-process image at SmallSettings(8) on
// 2 threads, which every farm render of those settings must equal byte for byte.
const render::World& TestWorld();
const farm::SceneBundle& TestBundle();
const image::Image& LocalImage();

// Farm options for tests: short heartbeats and timeouts, no progress bar, the built worker.
coordinator::FarmOptions TestOptions();

// True when both images have the same size and the same bits in every channel.
bool SameBytes(const image::Image& a, const image::Image& b);

// A private folder, removed at the end of the test; for ipc:// endpoints and logs.
class TempDir {
public:
    TempDir();
    ~TempDir();
    const std::string& path() const { return path_; }
    std::string Endpoint(const std::string& name) const { return "ipc://" + path_ + "/" + name; }

private:
    std::string path_;
};

// A private folder of CURVE keys for a farm test: coordinator.key and coordinator.pub, the
// allow-list folder "authorized", and the workers' key pairs beside them. A key that cannot
// be written stops the test program.
class KeyFolder {
public:
    KeyFolder();  // writes the coordinator's pair and makes the allow-list folder
    std::string Path(const std::string& name) const { return dir_.path() + "/" + name; }
    std::string AllowList() const { return Path("authorized"); }
    const net::CurveKey& coordinatorKey() const { return *coordinatorKey_; }
    // Writes NAME.key and NAME.pub; `allowed` copies NAME.pub into the allow-list too.
    void MakeWorkerKey(const std::string& name, bool allowed) const;

private:
    TempDir dir_;
    std::optional<net::CurveKey> coordinatorKey_;
};

// A rayfarm-worker (or any program) started by a test. The destructor kills it with
// SIGKILL and reaps it, so no test leaves a process behind whatever its outcome.
class ChildProcess {
public:
    // stderr goes to `stderrPath` when given.
    ChildProcess(const std::string& binary, const std::vector<std::string>& args,
                 const std::string& stderrPath = "");
    ~ChildProcess();
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    pid_t pid() const { return pid_; }
    void Signal(int signal) const;
    // The wait status once it exited within `seconds`; nullopt if it is still running.
    std::optional<int> Wait(double seconds);

private:
    pid_t pid_ = -1;
    std::optional<int> status_;
};

std::string ReadFile(const std::string& path);

// A worker started by the test as a person would start a remote one: one thread, the given
// extra flags, its log at `logLevel` into `stderrPath` (inherited when empty).
std::unique_ptr<ChildProcess> StartWorker(const std::string& endpoint,
                                          std::vector<std::string> extra = {},
                                          const std::string& logLevel = "warn",
                                          const std::string& stderrPath = "");

// The stats of the worker with process id `pid`, or null.
const coordinator::WorkerStats* FindWorker(const coordinator::FarmOutput& out, int pid);

}  // namespace rayfarm::farmtest
