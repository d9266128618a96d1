#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "common/util/status.h"

namespace rayfarm::api {

// A request's JSON body, parsed as hostile input: nesting deeper than this is refused before
// the parser sees it (nothing the API takes nests more than four levels), and malformed JSON is
// an error naming the byte where it broke, never an exception.
inline constexpr int kMaxJsonDepth = 32;

Expected<nlohmann::json> ParseJsonBody(std::string_view body);

// The API's way to write JSON: compact, and text that is not UTF-8 (a worker's host name) is
// replaced by U+FFFD instead of throwing.
std::string DumpJson(const nlohmann::json& json);

}  // namespace rayfarm::api
