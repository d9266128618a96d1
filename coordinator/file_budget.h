// The file table is the one resource of a coordinator that peers can exhaust by connecting:
// each connection holds a descriptor. At the limit, accept() fails, real workers are locked
// out, the coordinator's own files (journal, image, database) cannot open, and libzmq 4.3.4
// aborts the process when an ipc:// accept fails so (its ipc_listener accepts EMFILE as no
// error it knows). So the coordinator raises its limit as far as the system lets it, and splits
// it: a share for its own files, a bound on connections still to say hello (ConnectionGate),
// and a bound on workers, beyond which a hello is refused and its connection closed.
#pragma once

#include <cstddef>

namespace rayfarm::coordinator {

struct FileBudget {
    size_t limit = 0;    // descriptors this process may hold (RLIMIT_NOFILE, soft)
    size_t own = 0;      // kept for the coordinator's files, sockets and HTTP clients
    size_t waiting = 0;  // connections not yet introduced, at once (ConnectionGate's hard bound)
    size_t workers = 0;  // introduced workers, at once
};

// The split of `limit` descriptors; `hardMaxWaiting` caps the waiting share of a large limit.
// Every share is at least 1 and together they never exceed the limit (a limit under 8 is
// treated as 8: no process runs with less).
FileBudget FileBudgetFor(size_t limit, size_t hardMaxWaiting);

// Raises this process's soft RLIMIT_NOFILE to its hard limit (the most an unprivileged process
// may ask for; a system whose hard limit is unlimited gets 2^20) and returns the limit in
// force afterwards: the soft limit as it was when raising is not allowed.
size_t RaiseOpenFileLimit();

}  // namespace rayfarm::coordinator
