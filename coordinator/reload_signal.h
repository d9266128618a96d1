#pragma once

namespace rayfarm::coordinator {

// SIGHUP, caught while a farm render with CURVE runs: the operator's "read the allow-list
// again now", so a worker whose key file was removed loses its current connection at once
// instead of at the next periodic check. The handler only records the signal; the broker's
// loop takes it between polls (a signal interrupts the poll, so it is seen at once). The
// previous handler is restored when the object goes away.
class ReloadSignal {
public:
    ReloadSignal();
    ~ReloadSignal();
    ReloadSignal(const ReloadSignal&) = delete;
    ReloadSignal& operator=(const ReloadSignal&) = delete;

    // True once for every SIGHUP (or burst of them) since the last call.
    static bool Take();
};

}  // namespace rayfarm::coordinator
