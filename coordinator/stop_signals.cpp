#include "coordinator/stop_signals.h"

#include <csignal>

#include "coordinator/signal_handler.h"

namespace rayfarm::coordinator {
namespace {

volatile std::sig_atomic_t received = 0;
struct sigaction previousInt {};
struct sigaction previousTerm {};

extern "C" void RecordStopSignal(int signal) { received = signal; }

}  // namespace

StopSignals::StopSignals() {
    received = 0;
    InstallInterruptingHandler(SIGINT, RecordStopSignal, &previousInt);
    InstallInterruptingHandler(SIGTERM, RecordStopSignal, &previousTerm);
}

StopSignals::~StopSignals() {
    sigaction(SIGINT, &previousInt, nullptr);
    sigaction(SIGTERM, &previousTerm, nullptr);
}

int StopSignals::Received() { return received; }

}  // namespace rayfarm::coordinator
