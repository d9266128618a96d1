#pragma once

#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "common/farm/bundle.h"
#include "common/render/settings.h"

namespace rayfarm::cli {

// What `rayfarm submit` sends: the body of POST /api/jobs (docs/api.md) and the bundle's files
// by their blob hash (SHA-256), of which it uploads those the service lacks. (clang-tidy 14
// flags every struct with a nlohmann::json member: the library's noexcept moves hold throws
// it cannot rule out.)
struct SubmissionRequest {  // NOLINT(bugprone-exception-escape)
    nlohmann::json body;
    std::map<std::string, std::string> blobs;  // hash -> bytes
};

// Every setting is sent, resolved (settings_json.h), so the service renders exactly what
// `rayfarm render` with the same scene and flags would.
SubmissionRequest BuildSubmission(const farm::SceneBundle& bundle,
                                  const render::RenderSettings& settings, const std::string& name,
                                  const std::string& owner, int64_t priority);

}  // namespace rayfarm::cli
