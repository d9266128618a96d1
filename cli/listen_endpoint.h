#pragma once

#include <string>

#include "common/util/status.h"

namespace rayfarm::cli {

// Checks a --listen endpoint before the farm starts: ZeroMQ answers "Invalid argument" to
// "127.0.0.1:5555" (no transport) and quietly takes port 99999 modulo 65536, so both are
// refused here with what to write instead. Admits tcp://HOST:PORT with PORT 1..65535 or *
// (any free port) and ipc://PATH.
[[nodiscard]] Status CheckListenEndpoint(const std::string& endpoint);

}  // namespace rayfarm::cli
