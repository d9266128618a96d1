// docs/openapi.json against the server: every documented path and method is routed, every
// documented status is what the server answers in a case made to get it (and every status a
// case gets is documented), and the answers carry the fields their schema requires.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include "api/test_server.h"
#include "service/blob_hash.h"

namespace rayfarm::api {
namespace {

using Json = nlohmann::json;
using test::TestServer;

Json ReadOpenApi() {
    std::ifstream in(RAYFARM_OPENAPI);
    std::stringstream text;
    text << in.rdbuf();
    return Json::parse(text.str());
}

// The schema `schema` names, through $ref.
const Json& Resolve(const Json& doc, const Json& schema) {
    if (!schema.contains("$ref")) return schema;
    const std::string ref = schema.at("$ref");
    const std::string prefix = "#/components/schemas/";
    return doc.at("components").at("schemas").at(ref.substr(prefix.size()));
}

// Appends to `problems` every required field missing from `value`, at any depth the schema
// describes (objects' properties, arrays' items, allOf).
void CheckRequired(const Json& doc, const Json& schemaOrRef, const Json& value,
                   const std::string& where, std::vector<std::string>& problems) {
    const Json& schema = Resolve(doc, schemaOrRef);
    if (schema.contains("allOf")) {
        for (const Json& part : schema.at("allOf"))
            CheckRequired(doc, part, value, where, problems);
        return;
    }
    if (value.is_null()) {
        if (!schema.value("nullable", false)) problems.push_back(where + " is null");
        return;
    }
    if (schema.contains("required")) {
        for (const Json& field : schema.at("required")) {
            if (!value.is_object() || !value.contains(field.get<std::string>())) {
                problems.push_back(where + " lacks \"" + field.get<std::string>() + "\"");
            }
        }
    }
    if (schema.contains("properties") && value.is_object()) {
        for (const auto& [name, property] : schema.at("properties").items()) {
            if (value.contains(name)) {
                CheckRequired(doc, property, value.at(name), where + "." + name, problems);
            }
        }
    }
    if (schema.contains("items") && value.is_array()) {
        for (size_t i = 0; i < value.size(); ++i) {
            CheckRequired(doc, schema.at("items"), value[i], where + "[" + std::to_string(i) + "]",
                          problems);
        }
    }
}

struct Case {
    TestServer* server;
    std::string method;   // "get", "post", "put" as the document spells them
    std::string docPath;  // the document's path template
    std::string url;
    std::string body;
    std::string contentType = "application/json";
    int expected = 200;
};

struct Answer {
    int status = 0;
    std::string body;
    std::string contentType;
};

Answer Send(const Case& c) {
    auto client = c.server->Client();
    Answer answer;
    if (c.method == "get") {
        const bool stream = c.docPath == "/api/events";
        httplib::Result r = client->Get(
            c.url.c_str(), httplib::Headers{},
            [&](const httplib::Response& res) {
                answer.status = res.status;
                answer.contentType = res.get_header_value("Content-Type");
                return true;
            },
            [&](const char* data, size_t length) {
                answer.body.append(data, length);
                // An open stream never ends: its first bytes are enough.
                return !(stream && answer.status == 200);
            });
        (void)r;
        return answer;
    }
    httplib::Result r = c.method == "post"
                            ? client->Post(c.url.c_str(), c.body, c.contentType.c_str())
                            : client->Put(c.url.c_str(), c.body, c.contentType.c_str());
    if (!r) return answer;
    answer.status = r->status;
    answer.body = r->body;
    answer.contentType = r->get_header_value("Content-Type");
    return answer;
}

TEST(OpenApi, TheDocumentDescribesTheServer) {
    const Json doc = ReadOpenApi();
    ASSERT_EQ(doc.at("openapi").get<std::string>().substr(0, 2), "3.");

    HttpApiOptions options;
    options.maxJsonBytes = 64 << 10;
    options.maxBlobBytes = 1 << 20;
    TestServer server(options);
    const service::JobId queued = server.Submit("queued");
    const service::JobId done = server.Submit("done");
    server.RecordAllTiles(done, true);
    const service::JobId toCancel = server.Submit("to cancel");
    // A server with no room for streams or images: their 503s.
    HttpApiOptions starvedOptions;
    starvedOptions.maxEventStreams = 0;
    starvedOptions.maxImageAssemblies = 0;
    TestServer starved(starvedOptions);
    const service::JobId starvedDone = starved.Submit();
    starved.RecordAllTiles(starvedDone, true);

    const std::string q = std::to_string(queued), d = std::to_string(done);
    const std::string unknown = "999999";
    const std::string fresh = "fresh bytes", freshHash = service::BlobHash(fresh);
    const std::string bigJson(70 << 10, ' ');
    const std::string bigBlob(2 << 20, 'b');
    Json unstored = test::SubmissionBody();
    unstored["bundle"]["files"][0]["hash"] = service::BlobHash("not stored");
    const std::string bin = "application/octet-stream";

    // The loop's tick, as the service's loop makes it, for the health check's 200 (the first
    // case, well within its bound); the starved server's loop never ticked: its 503.
    server.board().Tick(service::FarmStatusBoard::Clock::now());

    const std::vector<Case> cases = {
        {&server, "get", "/api/health", "/api/health", ""},
        {&starved, "get", "/api/health", "/api/health", "", "", 503},
        {&server, "post", "/api/blobs/missing", "/api/blobs/missing",
         Json{{"hashes", {freshHash}}}.dump()},
        {&server, "post", "/api/blobs/missing", "/api/blobs/missing", R"({"hashes":[1]})", "", 400},
        {&server, "post", "/api/blobs/missing", "/api/blobs/missing", bigJson, "", 413},
        {&server, "put", "/api/blobs/{hash}", "/api/blobs/" + freshHash, fresh, bin, 201},
        {&server, "put", "/api/blobs/{hash}", "/api/blobs/" + freshHash, fresh, bin, 200},
        {&server, "put", "/api/blobs/{hash}", "/api/blobs/" + freshHash, "other", bin, 400},
        {&server, "put", "/api/blobs/{hash}", "/api/blobs/" + service::BlobHash(bigBlob), bigBlob,
         bin, 413},
        {&server, "get", "/api/jobs", "/api/jobs?limit=2&order=newest", ""},
        {&server, "get", "/api/jobs", "/api/jobs?limit=0", "", "", 400},
        {&server, "post", "/api/jobs", "/api/jobs", test::SubmissionBody("more").dump(), "", 201},
        {&server, "post", "/api/jobs", "/api/jobs", "{", "", 400},
        {&server, "post", "/api/jobs", "/api/jobs", unstored.dump(), "", 409},
        {&server, "post", "/api/jobs", "/api/jobs", bigJson, "", 413},
        {&server, "get", "/api/jobs/{id}", "/api/jobs/" + q, ""},
        {&server, "get", "/api/jobs/{id}", "/api/jobs/" + unknown, "", "", 404},
        {&server, "post", "/api/jobs/{id}/pause", "/api/jobs/" + q + "/pause", ""},
        {&server, "post", "/api/jobs/{id}/pause", "/api/jobs/" + unknown + "/pause", "", "", 404},
        {&server, "post", "/api/jobs/{id}/pause", "/api/jobs/" + d + "/pause", "", "", 409},
        {&server, "post", "/api/jobs/{id}/resume", "/api/jobs/" + q + "/resume", ""},
        {&server, "post", "/api/jobs/{id}/resume", "/api/jobs/" + unknown + "/resume", "", "", 404},
        {&server, "post", "/api/jobs/{id}/resume", "/api/jobs/" + d + "/resume", "", "", 409},
        {&server, "post", "/api/jobs/{id}/cancel",
         "/api/jobs/" + std::to_string(toCancel) + "/cancel", ""},
        {&server, "post", "/api/jobs/{id}/cancel", "/api/jobs/" + unknown + "/cancel", "", "", 404},
        {&server, "post", "/api/jobs/{id}/cancel", "/api/jobs/" + d + "/cancel", "", "", 409},
        {&server, "put", "/api/jobs/{id}/priority", "/api/jobs/" + q + "/priority",
         R"({"priority":5})"},
        {&server, "put", "/api/jobs/{id}/priority", "/api/jobs/" + q + "/priority", "{}", "", 400},
        {&server, "put", "/api/jobs/{id}/priority", "/api/jobs/" + unknown + "/priority",
         R"({"priority":5})", "", 404},
        {&server, "put", "/api/jobs/{id}/priority", "/api/jobs/" + d + "/priority",
         R"({"priority":5})", "", 409},
        {&server, "get", "/api/jobs/{id}/preview.png", "/api/jobs/" + q + "/preview.png", ""},
        {&server, "get", "/api/jobs/{id}/preview.png", "/api/jobs/" + unknown + "/preview.png", "",
         "", 404},
        {&starved, "get", "/api/jobs/{id}/preview.png",
         "/api/jobs/" + std::to_string(starvedDone) + "/preview.png", "", "", 503},
        {&server, "get", "/api/jobs/{id}/image", "/api/jobs/" + d + "/image?format=exr", ""},
        {&server, "get", "/api/jobs/{id}/image", "/api/jobs/" + d + "/image?format=gif", "", "",
         400},
        {&server, "get", "/api/jobs/{id}/image", "/api/jobs/" + unknown + "/image", "", "", 404},
        {&server, "get", "/api/jobs/{id}/image", "/api/jobs/" + q + "/image", "", "", 409},
        {&starved, "get", "/api/jobs/{id}/image",
         "/api/jobs/" + std::to_string(starvedDone) + "/image", "", "", 503},
        {&server, "get", "/api/workers", "/api/workers", ""},
        {&server, "get", "/api/events", "/api/events?after=0", ""},
        {&server, "get", "/api/events", "/api/events?after=x", "", "", 400},
        {&starved, "get", "/api/events", "/api/events", "", "", 503},
        {&server, "get", "/metrics", "/metrics", ""},
    };

    std::set<std::tuple<std::string, std::string, int>> answered;
    for (const Case& c : cases) {
        SCOPED_TRACE(c.method + " " + c.url);
        ASSERT_TRUE(doc.at("paths").contains(c.docPath));
        const Json& operation = doc.at("paths").at(c.docPath).at(c.method);
        const Answer answer = Send(c);
        EXPECT_EQ(answer.status, c.expected) << answer.body.substr(0, 300);
        const std::string status = std::to_string(answer.status);
        ASSERT_TRUE(operation.at("responses").contains(status))
            << "status " << status << " is not documented";
        answered.insert({c.docPath, c.method, answer.status});
        const Json& response = operation.at("responses").at(status);
        if (!response.contains("content")) continue;
        const Json& content = response.at("content");
        if (content.contains("application/json")) {
            EXPECT_EQ(answer.contentType, "application/json");
            const Json body = Json::parse(answer.body, nullptr, false);
            std::vector<std::string> problems;
            CheckRequired(doc, content.at("application/json").at("schema"), body, "body", problems);
            EXPECT_TRUE(problems.empty()) << problems.front();
        } else {
            bool documented = false;
            for (const auto& [type, ignored] : content.items()) {
                documented = documented || answer.contentType.rfind(type, 0) == 0;
            }
            EXPECT_TRUE(documented) << answer.contentType;
        }
    }
    // Every documented path, method and status was answered by some case.
    for (const auto& [path, methods] : doc.at("paths").items()) {
        for (const auto& [method, operation] : methods.items()) {
            for (const auto& [status, ignored] : operation.at("responses").items()) {
                EXPECT_TRUE(answered.count({path, method, std::stoi(status)}))
                    << method << " " << path << " " << status << " is documented, not tested";
            }
        }
    }
}

}  // namespace
}  // namespace rayfarm::api
