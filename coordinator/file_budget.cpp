#include "coordinator/file_budget.h"

#include <sys/resource.h>

#include <algorithm>

namespace rayfarm::coordinator {
namespace {

// Its own files need few (journal, image, database, a log, the monitor's sockets), but the
// HTTP API serves a client a descriptor each: an eighth of the limit, at least 32.
constexpr size_t kOwnShareDivisor = 8;
constexpr size_t kOwnAtLeast = 32;
constexpr size_t kSmallestLimit = 8;
// With no hard limit, what a soft one is raised to: more than any farm's workers.
constexpr rlim_t kUnlimitedBecomes = rlim_t(1) << 20;

}  // namespace

FileBudget FileBudgetFor(size_t limit, size_t hardMaxWaiting) {
    FileBudget budget;
    budget.limit = std::max(limit, kSmallestLimit);
    // At the smallest limits a quarter each for its files and the waiting, half for workers.
    budget.own = std::max(budget.limit / kOwnShareDivisor, std::min(kOwnAtLeast, budget.limit / 4));
    const size_t rest = budget.limit - budget.own;
    budget.waiting = std::clamp<size_t>(std::min(hardMaxWaiting, rest / 3), 1, rest - 1);
    budget.workers = rest - budget.waiting;
    return budget;
}

size_t RaiseOpenFileLimit() {
    rlimit limit{};
    if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return kSmallestLimit;
    rlimit raised = limit;
    raised.rlim_cur = limit.rlim_max == RLIM_INFINITY ? kUnlimitedBecomes : limit.rlim_max;
    if (raised.rlim_cur > limit.rlim_cur && setrlimit(RLIMIT_NOFILE, &raised) == 0) {
        return size_t(raised.rlim_cur);
    }
    return limit.rlim_cur == RLIM_INFINITY ? size_t(kUnlimitedBecomes) : size_t(limit.rlim_cur);
}

}  // namespace rayfarm::coordinator
