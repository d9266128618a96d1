#include "cli/service_client.h"

#include <httplib.h>

#include <cstdlib>

namespace rayfarm::cli {

std::string ServerUrl(const std::string& flag) {
    if (!flag.empty()) return flag;
    const char* env = std::getenv("RAYFARM_SERVER");
    return env != nullptr && *env != '\0' ? std::string(env) : std::string(kDefaultServer);
}

void AddServerFlag(CLI::App& cmd, std::string& server) {
    cmd.add_option("--server", server,
                   std::string("the service's HTTP API (default: $RAYFARM_SERVER, else ") +
                       kDefaultServer + "); $RAYFARM_TOKEN is sent as its token when set");
}

nlohmann::json Reply::Json() const { return nlohmann::json::parse(body, nullptr, false); }

std::string Reply::ErrorMessage() const {
    const nlohmann::json json = Json();
    if (json.is_object() && json.contains("error") && json["error"].is_string()) {
        return json["error"].get<std::string>() + " (HTTP " + std::to_string(status) + ")";
    }
    return "HTTP " + std::to_string(status);
}

Expected<ServiceClient> ServiceClient::Connect(const std::string& url) {
    if (url.rfind("http://", 0) != 0 && url.rfind("https://", 0) != 0) {
        return Status::Error("--server " + url + ": not an http:// or https:// URL");
    }
    auto client = std::make_unique<httplib::Client>(url);
    if (!client->is_valid()) return Status::Error("--server " + url + ": not a usable URL");
    // httplib sends a request's header and body apart; Nagle would hold a body back until
    // the service's ACK of the header, up to its 40 ms delayed ACK.
    client->set_tcp_nodelay(true);
    client->set_connection_timeout(5);
    client->set_read_timeout(60);
    client->set_write_timeout(60);
    if (const char* token = std::getenv("RAYFARM_TOKEN"); token != nullptr && *token != '\0') {
        client->set_bearer_token_auth(token);
    }
    return ServiceClient(url, std::move(client));
}

ServiceClient::ServiceClient(std::string url, std::unique_ptr<httplib::Client> client)
    : url_(std::move(url)), client_(std::move(client)) {}
ServiceClient::ServiceClient(ServiceClient&&) noexcept = default;
ServiceClient& ServiceClient::operator=(ServiceClient&&) noexcept = default;
ServiceClient::~ServiceClient() = default;

namespace {

Expected<Reply> ReplyOf(const httplib::Result& result, const std::string& url,
                        const std::string& path) {
    if (!result) {
        return Status::Error("cannot reach the rayfarm service at " + url + " (" +
                             httplib::to_string(result.error()) + ", asking " + path +
                             "): is `rayfarm serve` running there? (--server, $RAYFARM_SERVER)");
    }
    Reply reply;
    reply.status = result->status;
    reply.body = result->body;
    reply.contentType = result->get_header_value("Content-Type");
    return reply;
}

}  // namespace

Expected<Reply> ServiceClient::Get(const std::string& path) {
    return ReplyOf(client_->Get(path.c_str()), url_, path);
}

Expected<Reply> ServiceClient::Post(const std::string& path, const std::string& body,
                                    const std::string& contentType) {
    return ReplyOf(client_->Post(path.c_str(), body, contentType.c_str()), url_, path);
}

Expected<Reply> ServiceClient::Put(const std::string& path, const std::string& body,
                                   const std::string& contentType) {
    return ReplyOf(client_->Put(path.c_str(), body, contentType.c_str()), url_, path);
}

}  // namespace rayfarm::cli
