#include "coordinator/stop_signals.h"

#include <csignal>

namespace rayfarm::coordinator {
namespace {

volatile std::sig_atomic_t received = 0;
struct sigaction previousInt {};
struct sigaction previousTerm {};

extern "C" void RecordStopSignal(int signal) { received = signal; }

}  // namespace

StopSignals::StopSignals() {
    received = 0;
    struct sigaction action {};
    action.sa_handler = RecordStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;  // no SA_RESTART: the poll returns EINTR and the loop sees the signal
    sigaction(SIGINT, &action, &previousInt);
    sigaction(SIGTERM, &action, &previousTerm);
}

StopSignals::~StopSignals() {
    sigaction(SIGINT, &previousInt, nullptr);
    sigaction(SIGTERM, &previousTerm, nullptr);
}

int StopSignals::Received() { return received; }

}  // namespace rayfarm::coordinator
