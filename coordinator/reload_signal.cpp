#include "coordinator/reload_signal.h"

#include <csignal>

namespace rayfarm::coordinator {
namespace {

volatile std::sig_atomic_t received = 0;
struct sigaction previousHangup {};

extern "C" void RecordReloadSignal(int) { received = 1; }

}  // namespace

ReloadSignal::ReloadSignal() {
    received = 0;
    struct sigaction action {};
    action.sa_handler = RecordReloadSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;  // no SA_RESTART: the poll returns EINTR and the loop sees the signal
    sigaction(SIGHUP, &action, &previousHangup);
}

ReloadSignal::~ReloadSignal() { sigaction(SIGHUP, &previousHangup, nullptr); }

bool ReloadSignal::Take() {
    if (received == 0) return false;
    received = 0;
    return true;
}

}  // namespace rayfarm::coordinator
