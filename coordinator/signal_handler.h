#pragma once

#include <csignal>

namespace rayfarm::coordinator {

// Installs `handler` for `signal` without SA_RESTART, so the broker's poll returns EINTR and
// its loop sees the signal at once; the handler it replaces goes to `previous`.
inline void InstallInterruptingHandler(int signal, void (*handler)(int),
                                       struct sigaction* previous) {
    struct sigaction action {};
    action.sa_handler = handler;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;
    sigaction(signal, &action, previous);
}

}  // namespace rayfarm::coordinator
