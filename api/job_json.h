#pragma once

#include <vector>

#include <nlohmann/json.hpp>

#include "service/farm_status.h"
#include "service/job_store.h"

namespace rayfarm::api {

// The API's JSON for jobs, workers and events (docs/api.md and docs/openapi.json name every
// field). Times are milliseconds since 1970 UTC; rates are per second.

// The live activity of a job on the loop's board, or null when the board has none for it.
const service::JobActivity* FindActivity(const service::FarmStatus& status, service::JobId id);

// {"id","name","owner","state","priority","createdMs","tileCount","tilesDone","activity"}:
// activity is null when `activity` is.
nlohmann::json JobToJson(const service::JobSummary& job, const service::JobActivity* activity);
// The job with its "settings" (settings_json.h), "bundle" and "history". Settings that do not
// decode (a store written by a broken client) show as null rather than failing the job.
nlohmann::json JobDetailToJson(const service::Job& job,
                               const std::vector<service::StateChange>& history,
                               const service::JobActivity* activity);
nlohmann::json WorkerToJson(const service::WorkerStatus& worker);
// {"sequence","kind","job","worker","detail"}: job is null for events of no job.
nlohmann::json EventToJson(const service::FarmEvent& event);

}  // namespace rayfarm::api
