#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/default_owner.h"
#include "cli/exit_codes.h"
#include "cli/job_wait.h"
#include "cli/render_setting_flags.h"
#include "cli/scene_flags.h"
#include "cli/scene_input.h"
#include "cli/service_client.h"
#include "cli/submission_request.h"
#include "common/scene/load_scene.h"

namespace rayfarm::cli {
namespace {

struct SubmitFlags {
    SceneFlags scene;
    std::string output;  // when given, wait for the job and write its image here
    RenderSettingFlags settings;
    std::string transfer = "srgb";
    std::string name;
    std::string owner;
    int64_t priority = 0;
    std::string server;
    bool quiet = false;
};

// Uploads the blobs the service lacks; an error message, or "".
std::string UploadMissing(ServiceClient& client, const SubmissionRequest& request) {
    nlohmann::json hashes = nlohmann::json::array();
    for (const auto& [hash, bytes] : request.blobs) hashes.push_back(hash);
    Expected<Reply> missing =
        client.Post("/api/blobs/missing", nlohmann::json{{"hashes", hashes}}.dump());
    if (!missing.ok()) return missing.status().message();
    if (missing->status != 200) return "asking which blobs to send: " + missing->ErrorMessage();
    const nlohmann::json json = missing->Json();
    if (!json.is_object() || !json.contains("missing") || !json["missing"].is_array()) {
        return "the service's answer to /api/blobs/missing is not {\"missing\": [...]}";
    }
    for (const nlohmann::json& hash : json["missing"]) {
        auto it =
            hash.is_string() ? request.blobs.find(hash.get<std::string>()) : request.blobs.end();
        if (it == request.blobs.end()) return "the service asked for a blob it was not offered";
        Expected<Reply> put =
            client.Put("/api/blobs/" + it->first, it->second, "application/octet-stream");
        if (!put.ok()) return put.status().message();
        if (put->status != 200 && put->status != 201) {
            return "uploading blob " + it->first + ": " + put->ErrorMessage();
        }
    }
    return {};
}

int RunSubmit(const SubmitFlags& flags) {
    if (!flags.output.empty()) {
        if (Status s = CheckImageOutput(flags.output); !s.ok())
            return Fail(s.message(), kExitUsage);
    }
    // The scene read and its settings resolved exactly as `rayfarm render` does.
    Expected<farm::FarmScene> scene = ReadRenderFarmScene(flags.scene.path, flags.scene.Format());
    if (!scene.ok()) return Fail(scene.status().message(), kExitInput);
    const render::RenderSettings settings = MergeSettings(flags.settings, scene->image);
    if (Status s = CheckMergedSettings(settings); !s.ok()) return Fail(s.message(), kExitUsage);
    const std::string owner = flags.owner.empty() ? DefaultOwner(std::getenv("USER")) : flags.owner;
    const SubmissionRequest request =
        BuildSubmission(scene->bundle, settings, flags.name, owner, flags.priority);

    Expected<ServiceClient> client = ServiceClient::Connect(ServerUrl(flags.server));
    if (!client.ok()) return Fail(client.status().message(), kExitUsage);
    // A blob can go missing between the two calls only if the service lost it; once more.
    Expected<Reply> created = Status::Error("not sent");
    for (int attempt = 0; attempt < 2; ++attempt) {
        if (std::string error = UploadMissing(*client, request); !error.empty()) {
            return Fail(error, kExitFarm);
        }
        created = client->Post("/api/jobs", request.body.dump());
        if (!created.ok()) return Fail(created.status().message(), kExitFarm);
        if (created->status != 409) break;
    }
    if (created->status == 400) return Fail(created->ErrorMessage(), kExitInput);
    if (created->status != 201) return Fail(created->ErrorMessage(), kExitFarm);
    const nlohmann::json job = created->Json();
    if (!job.is_object() || !job.contains("id") || !job["id"].is_number_integer()) {
        return Fail("the service's answer to POST /api/jobs has no job id", kExitFarm);
    }
    const int64_t id = job["id"].get<int64_t>();
    std::printf("%lld\n", static_cast<long long>(id));
    std::fflush(stdout);
    if (flags.output.empty()) return kExitDone;
    return WaitForJob(
        *client, id, flags.output,
        flags.transfer == "linear" ? image::Transfer::kLinear : image::Transfer::kSrgb,
        flags.quiet);
}

}  // namespace

void RegisterSubmitCommand(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<SubmitFlags>();
    CLI::App* cmd = app.add_subcommand(
        "submit",
        "Submit a scene to a rayfarm service as a job (prints its id); with -o, wait "
        "for it and write its image");
    AddSceneFlags(*cmd, flags->scene,
                  "scene file (.sdl or .nff), or a scene bundle (.rfb: rayfarm bundle)");
    cmd->add_option("-o,--output", flags->output,
                    "wait for the job and write its image here, as rayfarm render would");
    AddRenderSettingFlags(*cmd, flags->settings);
    cmd->add_option("--transfer", flags->transfer, "with -o: srgb or linear, as render's")
        ->capture_default_str()
        ->check(CLI::IsMember({"srgb", "linear"}));
    cmd->add_option("--name", flags->name, "the job's name (default: the scene)");
    cmd->add_option("--owner", flags->owner,
                    "who submits it (default: $USER, else this account's name)");
    cmd->add_option("--priority", flags->priority, "higher is served first")
        ->capture_default_str()
        ->check(CLI::Range(int64_t(-1000000000), int64_t(1000000000)));
    AddServerFlag(*cmd, flags->server);
    cmd->add_flag("-q,--quiet", flags->quiet, "with -o: no progress");
    cmd->callback([flags, &exitCode] { exitCode = RunSubmit(*flags); });
}

}  // namespace rayfarm::cli
