#include "api/json_body.h"

namespace rayfarm::api {
namespace {

// The deepest nesting of [ and { outside strings.
int NestingDepth(std::string_view text) {
    int depth = 0, deepest = 0;
    bool inString = false, escaped = false;
    for (char c : text) {
        if (inString) {
            if (escaped) {
                escaped = false;
            } else if (c == '\\') {
                escaped = true;
            } else if (c == '"') {
                inString = false;
            }
            continue;
        }
        if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            deepest = std::max(deepest, ++depth);
            if (deepest > kMaxJsonDepth) return deepest;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return deepest;
}

}  // namespace

Expected<nlohmann::json> ParseJsonBody(std::string_view body) {
    if (NestingDepth(body) > kMaxJsonDepth) {
        return Status::Error("the JSON nests deeper than " + std::to_string(kMaxJsonDepth) +
                             " levels");
    }
    try {
        return nlohmann::json::parse(body);
    } catch (const nlohmann::json::parse_error& e) {
        return Status::Error("bad JSON at byte " + std::to_string(e.byte) +
                             (body.empty() ? std::string(": the body is empty") : std::string()));
    }
}

std::string DumpJson(const nlohmann::json& json) {
    return json.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace rayfarm::api
