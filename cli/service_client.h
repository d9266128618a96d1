#pragma once

#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/util/status.h"

namespace httplib {
class Client;
}

namespace rayfarm::cli {

// The service's client for the verbs that talk to `rayfarm serve` (submit, jobs, pause,
// resume, cancel, priority, wait): thin wrappers over its HTTP API (docs/api.md).

inline constexpr const char* kDefaultServer = "http://127.0.0.1:8080";

// The URL of --server, else $RAYFARM_SERVER, else kDefaultServer.
std::string ServerUrl(const std::string& flag);
// Adds --server to `cmd`.
void AddServerFlag(CLI::App& cmd, std::string& server);

// What the service answered: its status and body.
struct Reply {
    int status = 0;
    std::string body;
    std::string contentType;
    // The body as JSON (null when it is not).
    nlohmann::json Json() const;
    // The service's {"error": ...} message, or the status when there is none.
    std::string ErrorMessage() const;
};

class ServiceClient {
public:
    // `url` is http://HOST:PORT (or https://). $RAYFARM_TOKEN, when set, is sent as a bearer
    // token. Errors: a URL of another scheme.
    static Expected<ServiceClient> Connect(const std::string& url);
    ServiceClient(ServiceClient&&) noexcept;
    ServiceClient& operator=(ServiceClient&&) noexcept;
    ~ServiceClient();

    // Errors: the service cannot be reached (the message names the URL and why). Any HTTP
    // status is a Reply.
    Expected<Reply> Get(const std::string& path);
    Expected<Reply> Post(const std::string& path, const std::string& body,
                         const std::string& contentType = "application/json");
    Expected<Reply> Put(const std::string& path, const std::string& body,
                        const std::string& contentType = "application/json");
    const std::string& url() const { return url_; }

private:
    ServiceClient(std::string url, std::unique_ptr<httplib::Client> client);
    std::string url_;
    std::unique_ptr<httplib::Client> client_;
};

}  // namespace rayfarm::cli
