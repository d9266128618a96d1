#include "api/submission.h"

#include <map>
#include <set>
#include <utility>

#include "api/settings_json.h"
#include "api/stored_settings.h"
#include "common/farm/bundle.h"
#include "common/farm/peer_text.h"
#include "common/render/filter.h"
#include "common/render/tile.h"
#include "common/scene/file_source.h"
#include "service/blob_hash.h"

namespace rayfarm::api {
namespace {

constexpr size_t kMaxErrorBytes = 4096;

CheckedSubmission Refuse(int httpStatus, std::string error) {
    CheckedSubmission refused;
    refused.httpStatus = httpStatus;
    refused.error = std::move(error);
    return refused;
}

// A string member of at most `maxBytes` bytes; "" when absent.
Expected<std::string> TextMember(const nlohmann::json& body, const char* key, size_t maxBytes) {
    auto it = body.find(key);
    if (it == body.end() || it->is_null()) return std::string();
    if (!it->is_string()) return Status::Error(std::string("\"") + key + "\" must be a string");
    const std::string& text = it->get_ref<const std::string&>();
    if (text.size() > maxBytes) {
        return Status::Error(std::string("\"") + key + "\" is longer than " +
                             std::to_string(maxBytes) + " bytes");
    }
    return text;
}

Expected<int64_t> PriorityMember(const nlohmann::json& body) {
    auto it = body.find("priority");
    if (it == body.end() || it->is_null()) return int64_t(0);
    if (!it->is_number_integer() ||
        (it->is_number_unsigned() && it->get<uint64_t>() > uint64_t(kMaxPriority)) ||
        (!it->is_number_unsigned() &&
         (it->get<int64_t>() < -kMaxPriority || it->get<int64_t>() > kMaxPriority))) {
        return Status::Error("\"priority\" must be an integer from " +
                             std::to_string(-kMaxPriority) + " to " + std::to_string(kMaxPriority));
    }
    return it->get<int64_t>();
}

Expected<service::BundleManifest> BundleMember(const nlohmann::json& body) {
    auto it = body.find("bundle");
    if (it == body.end() || !it->is_object()) {
        return Status::Error("\"bundle\" must be an object {mainFile, format, files}");
    }
    const nlohmann::json& bundle = *it;
    service::BundleManifest manifest;
    Expected<std::string> mainFile = TextMember(bundle, "mainFile", kMaxBundleNameBytes);
    if (!mainFile.ok()) return Status::Error("bundle: " + mainFile.status().message());
    if (mainFile->empty()) return Status::Error("bundle: \"mainFile\" is required");
    manifest.mainFile = *mainFile;
    Expected<std::string> format = TextMember(bundle, "format", 8);
    if (!format.ok() || (*format != "sdl" && *format != "nff")) {
        return Status::Error("bundle: \"format\" must be \"sdl\" or \"nff\"");
    }
    manifest.format = *format;
    auto files = bundle.find("files");
    if (files == bundle.end() || !files->is_array() || files->empty()) {
        return Status::Error("bundle: \"files\" must be a non-empty array of {name, hash}");
    }
    if (files->size() > kMaxBundleFiles) {
        return Status::Error("bundle: more than " + std::to_string(kMaxBundleFiles) + " files");
    }
    std::set<std::string> names;
    for (const nlohmann::json& file : *files) {
        if (!file.is_object()) return Status::Error("bundle: each file must be {name, hash}");
        Expected<std::string> name = TextMember(file, "name", kMaxBundleNameBytes);
        Expected<std::string> hash = TextMember(file, "hash", 64);
        if (!name.ok() || name->empty()) {
            return Status::Error("bundle: a file's \"name\" must be a string of 1 to " +
                                 std::to_string(kMaxBundleNameBytes) + " bytes");
        }
        if (!hash.ok() || !service::IsBlobHash(*hash)) {
            return Status::Error("bundle: " + farm::PeerText(*name) +
                                 ": \"hash\" must be 64 lower-case hex digits (SHA-256)");
        }
        if (!names.insert(*name).second) {
            return Status::Error("bundle: " + farm::PeerText(*name) + " is named twice");
        }
        manifest.files.push_back({*name, *hash});
    }
    if (names.count(manifest.mainFile) == 0) {
        return Status::Error("bundle: the main file " + farm::PeerText(manifest.mainFile) +
                             " is not among its files");
    }
    return manifest;
}

}  // namespace

CheckedSubmission CheckSubmission(const nlohmann::json& body, service::JobStore& store) {
    if (!body.is_object()) return Refuse(400, "the body must be a JSON object");
    Expected<std::string> name = TextMember(body, "name", kMaxJobTextBytes);
    if (!name.ok()) return Refuse(400, name.status().message());
    Expected<std::string> owner = TextMember(body, "owner", kMaxJobTextBytes);
    if (!owner.ok()) return Refuse(400, owner.status().message());
    Expected<int64_t> priority = PriorityMember(body);
    if (!priority.ok()) return Refuse(400, priority.status().message());
    Expected<service::BundleManifest> bundle = BundleMember(body);
    if (!bundle.ok()) return Refuse(400, bundle.status().message());
    auto settingsJson = body.find("settings");
    if (settingsJson != body.end() && !settingsJson->is_object()) {
        return Refuse(400, "\"settings\" must be an object");
    }

    std::vector<std::string> hashes;
    hashes.reserve(bundle->files.size());
    for (const service::BundleFile& file : bundle->files) hashes.push_back(file.hash);
    Expected<std::vector<std::string>> missing = store.MissingBlobs(hashes);
    if (!missing.ok()) return Refuse(500, missing.status().message());
    if (!missing->empty()) {
        CheckedSubmission refused =
            Refuse(409, std::to_string(missing->size()) + " of the bundle's blobs are not stored:" +
                            " upload them (PUT /api/blobs/{hash}) and submit again");
        refused.missing = std::move(*missing);
        return refused;
    }

    // The scene parses from the blobs alone, as a worker will parse it.
    std::map<std::string, std::string> files;
    for (const service::BundleFile& file : bundle->files) {
        Expected<std::optional<std::string>> bytes = store.GetBlob(file.hash);
        if (!bytes.ok()) return Refuse(500, bytes.status().message());
        if (!bytes->has_value()) return Refuse(409, "blob " + file.hash + " went missing");
        files.emplace(file.name, std::move(**bytes));
    }
    scene::MemoryFileSource source(std::move(files));
    const scene::SceneFormat format =
        bundle->format == "nff" ? scene::SceneFormat::kNff : scene::SceneFormat::kSdl;
    Expected<farm::FarmScene> parsed = farm::ParseFarmScene(bundle->mainFile, format, source);
    if (!parsed.ok()) {
        // For the client, whose own file it names: long, but never unbounded.
        std::string message = parsed.status().message();
        if (message.size() > kMaxErrorBytes) message.resize(kMaxErrorBytes);
        return Refuse(400, message);
    }

    Expected<render::RenderSettings> settings = SettingsFromJson(
        settingsJson != body.end() ? *settingsJson : nlohmann::json::object(), parsed->image);
    if (!settings.ok()) return Refuse(400, settings.status().message());
    const render::Filter filter(settings->filter, settings->samplesPerAxis, settings->filterSigma);
    const render::FrameLayout layout(*settings, filter);

    CheckedSubmission accepted;
    accepted.job = service::NewJob{};
    accepted.job->name = name->empty() ? bundle->mainFile : *name;
    accepted.job->owner = *owner;
    accepted.job->priority = *priority;
    accepted.job->settings = EncodeStoredSettings(*settings);
    accepted.job->bundle = std::move(*bundle);
    accepted.job->tileCount = layout.tileCount();
    return accepted;
}

}  // namespace rayfarm::api
