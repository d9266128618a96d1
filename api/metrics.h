#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "service/farm_status.h"
#include "service/job_state.h"

namespace rayfarm::api {

// GET /metrics in the Prometheus text exposition format (version 0.0.4): jobs by state (every
// state, 0 when none), the farm's tiles and rays a second, workers alive, tiles accepted and
// bytes on the wire since the service started, its uptime.
std::string PrometheusMetrics(const std::map<service::JobState, int64_t>& jobsByState,
                              const service::FarmStatus& status);

}  // namespace rayfarm::api
