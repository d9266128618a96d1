#include "coordinator/stop_signals.h"

#include <csignal>

#include "coordinator/signal_handler.h"

namespace rayfarm::coordinator {
namespace {

volatile std::sig_atomic_t stopSignalReceived = 0;
struct sigaction previousInt {};
struct sigaction previousTerm {};

extern "C" void RecordStopSignal(int signal) { stopSignalReceived = signal; }

}  // namespace

StopSignals::StopSignals() {
    stopSignalReceived = 0;
    InstallInterruptingHandler(SIGINT, RecordStopSignal, &previousInt);
    InstallInterruptingHandler(SIGTERM, RecordStopSignal, &previousTerm);
}

StopSignals::~StopSignals() {
    sigaction(SIGINT, &previousInt, nullptr);
    sigaction(SIGTERM, &previousTerm, nullptr);
}

int StopSignals::Received() { return stopSignalReceived; }

}  // namespace rayfarm::coordinator
