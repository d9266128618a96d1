#include "coordinator/farm_processes.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "common/util/log.h"
#include "common/util/stopwatch.h"

namespace rayfarm::coordinator {

PrivateDir::PrivateDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "rayfarm-XXXXXX").string();
    if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
}

PrivateDir::~PrivateDir() {
    if (path_.empty()) return;
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
}

std::string DefaultWorkerBinary() {
    std::error_code error;
    std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
    if (error) return "rayfarm-worker";
    return (self.parent_path() / "rayfarm-worker").string();
}

std::string DescribeWaitStatus(int status) {
    if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
    if (WIFSIGNALED(status)) {
        return "killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
               strsignal(WTERMSIG(status)) + ")";
    }
    return "stopped (wait status " + std::to_string(status) + ")";
}

Status LocalWorkers::Start(int count, const std::string& binary,
                           const std::vector<std::string>& args) {
    if (access(binary.c_str(), X_OK) != 0) {
        return Status::Error("cannot run the worker binary " + binary + ": " +
                             std::strerror(errno));
    }
    // Everything the child needs is prepared before fork: between fork and exec only
    // async-signal-safe calls are allowed in a threaded process.
    std::vector<std::string> argvStrings;
    argvStrings.push_back(binary);
    argvStrings.insert(argvStrings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    argv.reserve(argvStrings.size() + 1);
    for (std::string& s : argvStrings) argv.push_back(s.data());
    argv.push_back(nullptr);
    const pid_t parent = getpid();

    for (int i = 0; i < count; ++i) {
        pid_t pid = fork();
        if (pid < 0) return Status::Error(std::string("fork: ") + std::strerror(errno));
        if (pid == 0) {
            prctl(PR_SET_PDEATHSIG, SIGTERM);
            if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
            execv(argv[0], argv.data());
            _exit(127);
        }
        pids_.push_back(pid);
        ++started_;
        spdlog::debug("farm: started local worker pid {}", pid);
    }
    return Status::Ok();
}

std::vector<LocalWorkers::Exit> LocalWorkers::Reap() {
    std::vector<Exit> exits;
    for (auto it = pids_.begin(); it != pids_.end();) {
        int status = 0;
        pid_t r = waitpid(*it, &status, WNOHANG);
        if (r == *it || (r < 0 && errno == ECHILD)) {
            exits.push_back({*it, r == *it ? DescribeWaitStatus(status) : "vanished"});
            it = pids_.erase(it);
        } else {
            ++it;
        }
    }
    return exits;
}

bool LocalWorkers::Owns(pid_t pid) const {
    return std::find(pids_.begin(), pids_.end(), pid) != pids_.end();
}

void LocalWorkers::Stop(double graceSeconds, const std::vector<pid_t>& released) {
    auto waitAll = [this](double seconds) {
        util::Stopwatch clock;
        for (;;) {
            Reap();
            if (pids_.empty() || clock.Seconds() >= seconds) return;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    };
    if (pids_.empty()) return;
    for (pid_t pid : pids_) {
        if (std::find(released.begin(), released.end(), pid) == released.end()) {
            kill(pid, SIGTERM);
        }
    }
    waitAll(graceSeconds);
    for (pid_t pid : pids_) kill(pid, SIGTERM);
    waitAll(2.0);
    for (pid_t pid : pids_) {
        spdlog::warn("farm: local worker pid {} ignored SIGTERM; killing it", pid);
        kill(pid, SIGKILL);
    }
    for (pid_t pid : pids_) waitpid(pid, nullptr, 0);
    pids_.clear();
}

}  // namespace rayfarm::coordinator
