#include "cli/job_wait.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "api/output_image.h"
#include "cli/cli_progress.h"
#include "cli/exit_codes.h"
#include "common/image/image.h"

namespace rayfarm::cli {
namespace {

constexpr std::chrono::milliseconds kPollInterval{500};

std::string LowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

// Writes beside the target, then renames: a failed write leaves no partial file.
Status WriteFileAtomically(const std::string& path, const std::string& bytes) {
    const std::string temporary = path + ".part";
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), std::streamsize(bytes.size()));
        if (!out) {
            std::error_code ignored;
            std::filesystem::remove(temporary, ignored);
            return Status::Error(path + ": cannot write the image");
        }
    }
    std::error_code error;
    std::filesystem::rename(temporary, path, error);
    if (error) return Status::Error(path + ": " + error.message());
    return Status::Ok();
}

// The reason of the job's last state change ("3 tiles failed"), or "".
std::string LastReason(ServiceClient& client, int64_t job) {
    Expected<Reply> detail = client.Get("/api/jobs/" + std::to_string(job));
    if (!detail.ok() || detail->status != 200) return {};
    const nlohmann::json json = detail->Json();
    if (!json.is_object() || !json.contains("history") || json["history"].empty()) return {};
    const nlohmann::json& last = json["history"].back();
    return last.value("reason", std::string());
}

}  // namespace

Status CheckImageOutput(const std::string& output) {
    const std::string ext = LowerExtension(output);
    if (!api::IsKnownImageExtension(ext)) {
        return Status::Error(output + ": unknown image format '" + ext +
                             "' (use .png .jpg .tif .exr .hdr .bmp .ppm or .tga)");
    }
    return image::CheckCanWrite(output);
}

int WaitForJob(ServiceClient& client, int64_t job, const std::string& output,
               image::Transfer transfer, bool quiet) {
    const std::string path = "/api/jobs/" + std::to_string(job);
    ProgressReporter progress(!quiet);
    std::string state;
    while (true) {
        Expected<Reply> reply = client.Get(path);
        if (!reply.ok()) return Fail(reply.status().message(), kExitFarm);
        if (reply->status == 404) return Fail("no job " + std::to_string(job), kExitUsage);
        if (reply->status != 200) return Fail(reply->ErrorMessage(), kExitFarm);
        const nlohmann::json json = reply->Json();
        state = json.value("state", std::string());
        const int total = int(json.value("tileCount", int64_t(0)));
        const int done = int(json.value("tilesDone", int64_t(0)));
        std::string detail = state;
        if (json.contains("activity") && json["activity"].is_object()) {
            detail += ", " + std::to_string(json["activity"].value("workers", 0)) + " workers";
        }
        progress.Update(done, total, detail);
        if (state == "done" || state == "failed" || state == "canceled") break;
        std::this_thread::sleep_for(kPollInterval);
    }
    progress.Finish();
    if (state != "done") {
        const std::string reason = LastReason(client, job);
        return Fail("job " + std::to_string(job) + " " + state +
                        (reason.empty() ? std::string() : ": " + reason),
                    kExitFarm);
    }
    std::string ext = LowerExtension(output);
    const std::string query = "?format=" + ext.substr(1) + "&transfer=" +
                              (transfer == image::Transfer::kLinear ? "linear" : "srgb");
    Expected<Reply> image = client.Get(path + "/image" + query);
    if (!image.ok()) return Fail(image.status().message(), kExitFarm);
    if (image->status != 200) return Fail(image->ErrorMessage(), kExitFarm);
    if (Status s = WriteFileAtomically(output, image->body); !s.ok()) {
        return Fail(s.message(), kExitWrite);
    }
    if (!quiet) std::printf("job %lld: wrote %s\n", static_cast<long long>(job), output.c_str());
    return kExitDone;
}

}  // namespace rayfarm::cli
