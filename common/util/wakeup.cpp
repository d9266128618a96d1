#include "common/util/wakeup.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace rayfarm::util {
namespace {

// Both ends non-blocking (a full pipe is raised already; an empty one has nothing to take)
// and closed across exec (the service starts worker processes).
bool MakeQuiet(int fd) {
    const int flags = ::fcntl(fd, F_GETFL);
    return flags >= 0 && ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0 &&
           ::fcntl(fd, F_SETFD, FD_CLOEXEC) == 0;
}

}  // namespace

Expected<Wakeup> Wakeup::Create() {
    int ends[2];
    if (::pipe(ends) != 0) {
        return Status::Error(std::string("cannot make a wake-up pipe: ") + std::strerror(errno));
    }
    Wakeup wakeup(ends[0], ends[1]);
    if (!MakeQuiet(ends[0]) || !MakeQuiet(ends[1])) {
        return Status::Error(std::string("cannot set up the wake-up pipe: ") +
                             std::strerror(errno));
    }
    return wakeup;
}

Wakeup::Wakeup(Wakeup&& other) noexcept
    : read_(std::exchange(other.read_, -1)), write_(std::exchange(other.write_, -1)) {}

Wakeup& Wakeup::operator=(Wakeup&& other) noexcept {
    if (this != &other) {
        Close();
        read_ = std::exchange(other.read_, -1);
        write_ = std::exchange(other.write_, -1);
    }
    return *this;
}

Wakeup::~Wakeup() { Close(); }

void Wakeup::Close() {
    if (read_ >= 0) ::close(read_);
    if (write_ >= 0) ::close(write_);
    read_ = write_ = -1;
}

void Wakeup::Raise() const {
    const char byte = 1;
    // EAGAIN: the pipe is full, so it is readable already; EINTR: try once more.
    for (int attempt = 0; attempt < 2; ++attempt) {
        if (::write(write_, &byte, 1) == 1 || errno != EINTR) return;
    }
}

bool Wakeup::Take() const {
    bool raised = false;
    char bytes[64];
    for (;;) {
        const ssize_t got = ::read(read_, bytes, sizeof bytes);
        if (got > 0) {
            raised = true;
            continue;
        }
        if (got < 0 && errno == EINTR) continue;
        return raised;  // empty (EAGAIN), or no pipe
    }
}

}  // namespace rayfarm::util
