#include "coordinator/reload_signal.h"

#include <csignal>

#include "coordinator/signal_handler.h"

namespace rayfarm::coordinator {
namespace {

volatile std::sig_atomic_t received = 0;
struct sigaction previousHangup {};

extern "C" void RecordReloadSignal(int) { received = 1; }

}  // namespace

ReloadSignal::ReloadSignal() {
    received = 0;
    InstallInterruptingHandler(SIGHUP, RecordReloadSignal, &previousHangup);
}

ReloadSignal::~ReloadSignal() { sigaction(SIGHUP, &previousHangup, nullptr); }

bool ReloadSignal::Take() {
    if (received == 0) return false;
    received = 0;
    return true;
}

}  // namespace rayfarm::coordinator
