#include "coordinator/reload_signal.h"

#include <csignal>

#include "coordinator/signal_handler.h"

namespace rayfarm::coordinator {
namespace {

volatile std::sig_atomic_t reloadRequested = 0;
struct sigaction previousHangup {};

extern "C" void RecordReloadSignal(int) { reloadRequested = 1; }

}  // namespace

ReloadSignal::ReloadSignal() {
    reloadRequested = 0;
    InstallInterruptingHandler(SIGHUP, RecordReloadSignal, &previousHangup);
}

ReloadSignal::~ReloadSignal() { sigaction(SIGHUP, &previousHangup, nullptr); }

bool ReloadSignal::Take() {
    if (reloadRequested == 0) return false;
    reloadRequested = 0;
    return true;
}

}  // namespace rayfarm::coordinator
