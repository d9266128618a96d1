#include "cli/submission_request.h"

#include "api/settings_json.h"
#include "service/blob_hash.h"

namespace rayfarm::cli {

SubmissionRequest BuildSubmission(const farm::SceneBundle& bundle,
                                  const render::RenderSettings& settings, const std::string& name,
                                  const std::string& owner, int64_t priority) {
    SubmissionRequest request;
    nlohmann::json files = nlohmann::json::array();
    for (const auto& [file, bytes] : bundle.files) {
        const std::string hash = service::BlobHash(bytes);
        files.push_back({{"name", file}, {"hash", hash}});
        request.blobs.emplace(hash, bytes);
    }
    request.body = {{"name", name.empty() ? bundle.mainFile : name},
                    {"owner", owner},
                    {"priority", priority},
                    {"settings", api::SettingsToJson(settings)},
                    {"bundle",
                     {{"mainFile", bundle.mainFile},
                      {"format", bundle.format == scene::SceneFormat::kNff ? "nff" : "sdl"},
                      {"files", files}}}};
    return request;
}

}  // namespace rayfarm::cli
