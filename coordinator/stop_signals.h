#pragma once

namespace rayfarm::coordinator {

// SIGINT and SIGTERM, caught while a farm render runs so the coordinator stops cleanly (its
// workers released, the journal synced, its private folder removed) instead of dying with
// everything in flight. The handler only records the signal; the broker's loop looks at it
// between polls (a signal interrupts the poll, so it is seen at once). The previous handlers
// are restored when the object goes away.
class StopSignals {
public:
    StopSignals();
    ~StopSignals();
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;

    // The signal received since the last construction (SIGINT or SIGTERM), or 0; it stays
    // readable after destruction, so the caller can choose its exit status.
    static int Received();
};

}  // namespace rayfarm::coordinator
