#include "api/metrics.h"

#include <cstdio>

namespace rayfarm::api {
namespace {

constexpr service::JobState kStates[] = {service::JobState::kQueued, service::JobState::kRunning,
                                         service::JobState::kPaused, service::JobState::kDone,
                                         service::JobState::kFailed, service::JobState::kCanceled};

void Family(std::string& out, const char* name, const char* type, const char* help) {
    out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
}

void Sample(std::string& out, const char* name, double value) {
    char number[64];
    std::snprintf(number, sizeof number, "%.17g", value);
    out += std::string(name) + " " + number + "\n";
}

}  // namespace

std::string PrometheusMetrics(const std::map<service::JobState, int64_t>& jobsByState,
                              const service::FarmStatus& status) {
    std::string out;
    Family(out, "rayfarm_jobs", "gauge", "Jobs in the store, by state.");
    for (service::JobState state : kStates) {
        auto it = jobsByState.find(state);
        out += "rayfarm_jobs{state=\"" + std::string(service::JobStateName(state)) + "\"} " +
               std::to_string(it == jobsByState.end() ? 0 : it->second) + "\n";
    }
    Family(out, "rayfarm_tiles_per_second", "gauge", "Tiles the farm accepts a second, recently.");
    Sample(out, "rayfarm_tiles_per_second", status.tilesPerSecond);
    Family(out, "rayfarm_rays_per_second", "gauge", "Rays of accepted tiles a second, recently.");
    Sample(out, "rayfarm_rays_per_second", status.raysPerSecond);
    Family(out, "rayfarm_workers_alive", "gauge", "Workers connected and heard from.");
    Sample(out, "rayfarm_workers_alive", status.workersAlive);
    Family(out, "rayfarm_tiles_accepted_total", "counter",
           "Tile results accepted since the service started.");
    Sample(out, "rayfarm_tiles_accepted_total", double(status.tilesAccepted));
    Family(out, "rayfarm_bytes_received_total", "counter",
           "Message payload bytes received from workers.");
    Sample(out, "rayfarm_bytes_received_total", double(status.bytesReceived));
    Family(out, "rayfarm_bytes_sent_total", "counter", "Message payload bytes sent to workers.");
    Sample(out, "rayfarm_bytes_sent_total", double(status.bytesSent));
    Family(out, "rayfarm_uptime_seconds", "gauge", "Seconds since the service started.");
    Sample(out, "rayfarm_uptime_seconds", status.uptimeSeconds);
    return out;
}

}  // namespace rayfarm::api
