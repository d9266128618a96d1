#pragma once

#include "common/util/status.h"

namespace rayfarm::util {

// A wake-up call from any thread to a loop that sleeps in poll(2) (zmq::poll included): Raise()
// makes fd() readable, so the loop's poll returns at once, and the loop's Take() says whether
// it was raised and makes fd() quiet again. A self-pipe: Raise() is one write(2), never blocks
// and is safe from any thread (and from a signal handler); raises between two takes are one.
class Wakeup {
public:
    // Errors: the process is out of file descriptors.
    static Expected<Wakeup> Create();

    Wakeup(Wakeup&& other) noexcept;
    Wakeup& operator=(Wakeup&& other) noexcept;
    ~Wakeup();
    Wakeup(const Wakeup&) = delete;
    Wakeup& operator=(const Wakeup&) = delete;

    void Raise() const;
    // True when Raise() was called since the last Take(). A Raise() that comes while Take()
    // runs is either seen by it or leaves fd() readable for the next poll: none is lost.
    bool Take() const;
    // Readable while raised; for the loop's poll (POLLIN), never to be read or written.
    int fd() const { return read_; }

private:
    Wakeup(int read, int write) : read_(read), write_(write) {}
    void Close();
    int read_ = -1;
    int write_ = -1;
};

}  // namespace rayfarm::util
