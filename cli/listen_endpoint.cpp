#include "cli/listen_endpoint.h"

#include <charconv>

namespace rayfarm::cli {
namespace {

constexpr const char* kExample = "e.g. tcp://*:5555, or ipc://PATH for this machine only";

bool StartsWith(const std::string& text, const char* prefix) { return text.rfind(prefix, 0) == 0; }

}  // namespace

Status CheckListenEndpoint(const std::string& endpoint) {
    const std::string quoted = "--listen '" + endpoint + "': ";
    if (StartsWith(endpoint, "ipc://")) {
        if (endpoint.size() == 6) return Status::Error(quoted + "ipc:// needs a path");
        return Status::Ok();
    }
    if (!StartsWith(endpoint, "tcp://")) {
        return Status::Error(quoted + "say which transport: tcp://HOST:PORT or ipc://PATH (" +
                             kExample + ")");
    }
    const std::string address = endpoint.substr(6);
    const size_t colon = address.rfind(':');
    if (colon == std::string::npos || colon == 0) {
        return Status::Error(quoted + "tcp:// needs HOST:PORT (" + kExample + ")");
    }
    const std::string port = address.substr(colon + 1);
    if (port == "*") return Status::Ok();
    unsigned value = 0;
    const char* end = port.data() + port.size();
    const auto [stop, error] = std::from_chars(port.data(), end, value);
    if (port.empty() || error != std::errc() || stop != end || value < 1 || value > 65535) {
        return Status::Error(quoted + "port '" + port + "' is not a port: use 1 to 65535, or * " +
                             "for any free port");
    }
    return Status::Ok();
}

}  // namespace rayfarm::cli
