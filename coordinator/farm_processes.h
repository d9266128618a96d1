#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "common/util/status.h"

namespace rayfarm::coordinator {

// A private folder (mode 0700, from mkdtemp) for the local workers' ipc:// endpoint, removed
// on every way out. path() is empty when it could not be made.
class PrivateDir {
public:
    PrivateDir();
    PrivateDir(const PrivateDir&) = delete;
    PrivateDir& operator=(const PrivateDir&) = delete;
    ~PrivateDir();
    const std::string& path() const { return path_; }

private:
    std::string path_;
};

// The rayfarm-worker beside the running executable (/proc/self/exe's folder).
std::string DefaultWorkerBinary();

// "exited with status 3", "killed by signal 9 (Killed)".
std::string DescribeWaitStatus(int status);

// The worker processes a coordinator starts on its own machine. They die with the thread
// that started them (PR_SET_PDEATHSIG), so a coordinator killed with -9 leaves no orphans.
class LocalWorkers {
public:
    LocalWorkers() = default;
    LocalWorkers(const LocalWorkers&) = delete;
    LocalWorkers& operator=(const LocalWorkers&) = delete;
    ~LocalWorkers() { Stop(0.0); }

    // Starts `count` processes of `binary` with `args`. Errors when the binary is not an
    // executable file or fork fails (processes already started stay owned).
    Status Start(int count, const std::string& binary, const std::vector<std::string>& args);

    struct Exit {
        pid_t pid;
        std::string how;  // DescribeWaitStatus
    };
    // Reaps children that have exited since the last call.
    std::vector<Exit> Reap();
    int running() const { return int(pids_.size()); }
    const std::vector<pid_t>& pids() const { return pids_; }  // running, by start order
    int started() const { return started_; }
    bool Owns(pid_t pid) const;

    // Waits up to `graceSeconds` for the children in `released` to exit on their own (they
    // were sent a Release and run --once), then sends SIGTERM, waits a little more, and
    // SIGKILLs whatever is left. A child not in `released` never joined (its hello came too
    // late, or never) and would wait for a render that is over: it gets SIGTERM at once.
    void Stop(double graceSeconds, const std::vector<pid_t>& released = {});

private:
    std::vector<pid_t> pids_;
    int started_ = 0;
};

}  // namespace rayfarm::coordinator
