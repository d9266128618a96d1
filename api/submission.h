#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "service/job_store.h"

namespace rayfarm::api {

// A job submitted to POST /api/jobs, checked before anything is stored:
//   {"name", "owner", "priority", "settings": {...settings_json.h...},
//    "bundle": {"mainFile", "format": "sdl"|"nff", "files": [{"name", "hash"}]}}
// Every blob the bundle names must be stored already; the scene must parse from them (with the
// textures its materials name); the settings then resolve against the scene as `rayfarm
// render` resolves them, and the job's tile count is that of their frame layout.

// Bounds on what a submission may name, so that a hostile one costs little to refuse.
inline constexpr size_t kMaxJobTextBytes = 256;      // name, owner
inline constexpr size_t kMaxBundleFiles = 10000;     // files of a bundle
inline constexpr size_t kMaxBundleNameBytes = 4096;  // a file's name
inline constexpr int64_t kMaxPriority = 1000000000;  // |priority|

struct CheckedSubmission {
    std::optional<service::NewJob> job;  // set when the submission is accepted
    // Otherwise why not: 400 (malformed, bad settings, a scene that does not parse: the
    // parser's file:line:column message), 409 (blobs not stored, listed in `missing`), 500
    // (the store failed).
    int httpStatus = 0;
    std::string error;
    std::vector<std::string> missing;
};

// Checks `body` against the store's blobs. The store is only read.
CheckedSubmission CheckSubmission(const nlohmann::json& body, service::JobStore& store);

}  // namespace rayfarm::api
