#include "api/job_json.h"

#include "api/settings_json.h"
#include "api/stored_settings.h"

namespace rayfarm::api {
namespace {

nlohmann::json ActivityToJson(const service::JobActivity& activity) {
    nlohmann::json tilesByWorker = nlohmann::json::object();
    for (const auto& [worker, tiles] : activity.tilesByWorker) tilesByWorker[worker] = tiles;
    return {{"workers", activity.workers},
            {"tilesPerSecond", activity.tilesPerSecond},
            {"raysPerSecond", activity.raysPerSecond},
            {"elapsedSeconds", activity.elapsedSeconds},
            {"etaSeconds",
             activity.etaSeconds ? nlohmann::json(*activity.etaSeconds) : nlohmann::json()},
            {"tilesByWorker", tilesByWorker}};
}

nlohmann::json HistoryToJson(const std::vector<service::StateChange>& history) {
    nlohmann::json entries = nlohmann::json::array();
    for (const service::StateChange& change : history) {
        entries.push_back(
            {{"atMs", change.atMs},
             {"from",
              change.from ? nlohmann::json(service::JobStateName(*change.from)) : nlohmann::json()},
             {"to", service::JobStateName(change.to)},
             {"reason", change.reason}});
    }
    return entries;
}

}  // namespace

const service::JobActivity* FindActivity(const service::FarmStatus& status, service::JobId id) {
    for (const service::JobActivity& activity : status.jobs) {
        if (activity.id == id) return &activity;
    }
    return nullptr;
}

nlohmann::json JobToJson(const service::JobSummary& job, const service::JobActivity* activity) {
    return {{"id", job.id},
            {"name", job.name},
            {"owner", job.owner},
            {"state", service::JobStateName(job.state)},
            {"priority", job.priority},
            {"createdMs", job.createdMs},
            {"tileCount", job.tileCount},
            {"tilesDone", job.tilesDone},
            {"activity", activity ? ActivityToJson(*activity) : nlohmann::json()}};
}

nlohmann::json JobDetailToJson(const service::Job& job,
                               const std::vector<service::StateChange>& history,
                               const service::JobActivity* activity) {
    nlohmann::json json = JobToJson(job.summary, activity);
    Expected<render::RenderSettings> settings = DecodeStoredSettings(job.settings);
    json["settings"] = settings.ok() ? SettingsToJson(*settings) : nlohmann::json();
    nlohmann::json files = nlohmann::json::array();
    for (const service::BundleFile& file : job.bundle.files) {
        files.push_back({{"name", file.name}, {"hash", file.hash}});
    }
    json["bundle"] = {
        {"mainFile", job.bundle.mainFile}, {"format", job.bundle.format}, {"files", files}};
    json["history"] = HistoryToJson(history);
    return json;
}

nlohmann::json WorkerToJson(const service::WorkerStatus& w) {
    return {{"id", w.id},
            {"keyName", w.keyName},
            {"host", w.host},
            {"pid", w.pid},
            {"threads", w.threads},
            {"state", w.state},
            {"reason", w.reason},
            {"job", w.job ? nlohmann::json(*w.job) : nlohmann::json()},
            {"tiles", w.tiles},
            {"tilesPerSecond", w.tilesPerSecond},
            {"raysPerSecond", w.raysPerSecond},
            {"secondsSinceHeard", w.secondsSinceHeard}};
}

nlohmann::json EventToJson(const service::FarmEvent& event) {
    return {{"sequence", event.sequence},
            {"kind", event.kind},
            {"job", event.job ? nlohmann::json(*event.job) : nlohmann::json()},
            {"worker", event.worker},
            {"detail", event.detail}};
}

}  // namespace rayfarm::api
