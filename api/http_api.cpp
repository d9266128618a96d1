#include "api/http_api.h"

#include <httplib.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <optional>
#include <string_view>
#include <thread>
#include <utility>

#include "api/event_stream.h"
#include "api/job_image.h"
#include "api/job_json.h"
#include "api/json_body.h"
#include "api/metrics.h"
#include "api/output_image.h"
#include "api/stored_settings.h"
#include "api/submission.h"
#include "common/farm/peer_text.h"
#include "common/util/log.h"
#include "service/blob_hash.h"
#include "web/dashboard_assets.h"

namespace rayfarm::api {
namespace {

using Json = nlohmann::json;

constexpr const char* kJsonType = "application/json";
constexpr const char* kTokenCookie = "rayfarm_token";
// How long an event stream waits for events before it looks at the server again: bounds Stop.
constexpr std::chrono::milliseconds kStreamPoll{250};
constexpr const char* kHealthPath = "/api/health";

void ReplyJson(httplib::Response& res, int status, const Json& body) {
    res.status = status;
    res.set_content(DumpJson(body), kJsonType);
}

void ReplyError(httplib::Response& res, int status, const std::string& message) {
    ReplyJson(res, status, {{"error", message}});
}

bool IsLoopbackHost(const std::string& host) {
    return host == "127.0.0.1" || host == "localhost" || host == "::1" ||
           host.rfind("127.", 0) == 0;
}

// Equal without leaking, through the time taken, how long a prefix matched.
// (A token's length is not worth hiding.)
bool SameSecret(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    unsigned char differ = 0;
    for (size_t i = 0; i < a.size(); ++i) differ |= static_cast<unsigned char>(a[i] ^ b[i]);
    return differ == 0;
}

// The token a request carries: "Authorization: Bearer T", else the cookie the dashboard sets
// (EventSource cannot send headers). Never a URL parameter: URLs end up in logs.
std::string PresentedToken(const httplib::Request& req) {
    const std::string auth = req.get_header_value("Authorization");
    constexpr std::string_view kBearer = "Bearer ";
    if (auth.rfind(kBearer, 0) == 0) return auth.substr(kBearer.size());
    const std::string cookies = req.get_header_value("Cookie");
    const std::string key = std::string(kTokenCookie) + "=";
    for (size_t at = 0; at < cookies.size();) {
        size_t end = cookies.find(';', at);
        if (end == std::string::npos) end = cookies.size();
        std::string_view cookie(cookies.data() + at, end - at);
        while (!cookie.empty() && cookie.front() == ' ') cookie.remove_prefix(1);
        if (cookie.rfind(key, 0) == 0) return std::string(cookie.substr(key.size()));
        at = end + 1;
    }
    return {};
}

std::optional<service::JobId> JobIdOf(const httplib::Request& req) {
    if (req.matches.size() < 2) return std::nullopt;
    const std::string text = req.matches[1].str();
    service::JobId id = 0;
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
    if (ec != std::errc() || ptr != text.data() + text.size() || id <= 0) return std::nullopt;
    return id;
}

// A request body, read whole but kept only up to `limit` bytes.
struct Body {
    std::string bytes;
    bool tooLarge = false;
    bool broken = false;  // the connection failed or timed out before the body was in
};

Body ReadBody(const httplib::Request& req, const httplib::ContentReader& reader, size_t limit) {
    Body body;
    const bool read = reader([&](const char* data, size_t length) {
        // The rest is read and dropped, so the client still hears the 413.
        if (body.tooLarge || body.bytes.size() + length > limit) {
            body.tooLarge = true;
            body.bytes.clear();
            return true;
        }
        body.bytes.append(data, length);
        return true;
    });
    if (!read && !body.tooLarge) {
        // httplib skips a body above the server's payload limit without handing any of it over.
        const uint64_t length = req.get_header_value<uint64_t>("Content-Length");
        body.tooLarge = length > limit;
        body.broken = !body.tooLarge;
    }
    return body;
}

// The reply for a body ReadBody could not take; false when there is none to make.
bool RefuseBody(const Body& body, size_t limit, httplib::Response& res) {
    if (body.tooLarge) {
        ReplyError(res, 413, "the body is over " + std::to_string(limit) + " bytes");
        return true;
    }
    if (body.broken) {
        ReplyError(res, 400, "the body could not be read whole");
        return true;
    }
    return false;
}

// Takes one of a capped number of slots for the life of a request, or none.
class SlotHold {
public:
    explicit SlotHold(StreamSlots& slots) : slots_(slots), held_(slots.TryTake()) {}
    ~SlotHold() {
        if (held_) slots_.Give();
    }
    SlotHold(const SlotHold&) = delete;
    SlotHold& operator=(const SlotHold&) = delete;
    bool held() const { return held_; }

private:
    StreamSlots& slots_;
    bool held_;
};

}  // namespace

struct HttpApi::Impl {
    service::JobStore& store;
    service::FarmStatusBoard& status;
    HttpApiOptions options;
    std::function<void()> onJobsChanged;
    httplib::Server server;
    std::thread thread;
    std::atomic<bool> stopping{false};
    int port = 0;
    StreamSlots streamSlots;
    StreamSlots imageSlots;

    Impl(service::JobStore& jobStore, service::FarmStatusBoard& farmStatus,
         HttpApiOptions apiOptions, std::function<void()> jobsChanged)
        : store(jobStore),
          status(farmStatus),
          options(std::move(apiOptions)),
          onJobsChanged(std::move(jobsChanged)),
          streamSlots(this->options.maxEventStreams),
          imageSlots(this->options.maxImageAssemblies) {}

    void Changed(service::JobId id, const std::string& detail) {
        service::FarmEvent event;
        event.kind = "job";
        event.job = id;
        event.detail = detail;
        status.Emit(std::move(event));
        if (onJobsChanged) onJobsChanged();
    }

    // The job as JSON with its live activity, or a reply of why not (false).
    bool ReplyJob(httplib::Response& res, service::JobId id, int httpStatus, bool detail) {
        Expected<std::optional<service::Job>> job = store.GetJob(id);
        if (!job.ok()) {
            ReplyError(res, 500, job.status().message());
            return false;
        }
        if (!job->has_value()) {
            ReplyError(res, 404, "no job " + std::to_string(id));
            return false;
        }
        const service::FarmStatus latest = status.Latest();
        const service::JobActivity* activity = FindActivity(latest, id);
        if (!detail) {
            ReplyJson(res, httpStatus, JobToJson((*job)->summary, activity));
            return true;
        }
        Expected<std::vector<service::StateChange>> history = store.History(id);
        if (!history.ok()) {
            ReplyError(res, 500, history.status().message());
            return false;
        }
        ReplyJson(res, httpStatus, JobDetailToJson(**job, *history, activity));
        return true;
    }

    void Routes();
    void ListJobs(const httplib::Request& req, httplib::Response& res);
    void SubmitJob(const httplib::Request& req, httplib::Response& res,
                   const httplib::ContentReader& reader);
    void ChangeState(const httplib::Request& req, httplib::Response& res);
    void ChangePriority(const httplib::Request& req, httplib::Response& res,
                        const httplib::ContentReader& reader);
    void JobImage(const httplib::Request& req, httplib::Response& res, bool preview);
    void MissingBlobs(const httplib::Request& req, httplib::Response& res,
                      const httplib::ContentReader& reader);
    void PutBlob(const httplib::Request& req, httplib::Response& res,
                 const httplib::ContentReader& reader);
    void Events(const httplib::Request& req, httplib::Response& res);
    void Health(httplib::Response& res);
    httplib::Server::HandlerResponse Admit(const httplib::Request& req, httplib::Response& res);
};

// Before routing, with the headers only: the token, and a body the API can bound.
httplib::Server::HandlerResponse HttpApi::Impl::Admit(const httplib::Request& req,
                                                      httplib::Response& res) {
    // The dashboard's files (web/) are the same for everyone and hold no data: served without
    // the token, so that the page loads and asks for it; all it shows comes from /api/.
    const bool readOnly = req.method == "GET" || req.method == "HEAD";
    const bool dashboardFile = readOnly && web::DashboardAsset(req.path).has_value();
    // The health check too: Kubernetes' HTTP probes send only headers written into the pod's
    // spec (never a Secret's), and its answer is "working or not, and why", nothing of a job.
    const bool healthCheck = readOnly && req.path == kHealthPath;
    if (!options.token.empty() && !dashboardFile && !healthCheck &&
        !SameSecret(PresentedToken(req), options.token)) {
        res.set_header("WWW-Authenticate", "Bearer");
        ReplyError(res, 401, "this service needs its token: Authorization: Bearer TOKEN");
        return httplib::Server::HandlerResponse::Handled;
    }
    // A chunked body has no length to refuse early, and httplib would keep all of it.
    const std::string encoding = req.get_header_value("Transfer-Encoding");
    if (!encoding.empty() && encoding != "identity") {
        res.set_header("Connection", "close");
        ReplyError(res, 411, "send the body with a Content-Length");
        return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
}

void HttpApi::Impl::ListJobs(const httplib::Request& req, httplib::Response& res) {
    service::JobQuery query;
    if (req.has_param("limit")) {
        const std::string text = req.get_param_value("limit");
        int limit = 0;
        auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), limit);
        if (ec != std::errc() || ptr != text.data() + text.size() || limit < 1 ||
            limit > service::kMaxJobsPerPage) {
            ReplyError(res, 400, "limit must be 1 to " + std::to_string(service::kMaxJobsPerPage));
            return;
        }
        query.limit = limit;
    }
    if (req.has_param("after")) {
        const std::string text = req.get_param_value("after");
        service::JobId after = 0;
        auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), after);
        if (ec != std::errc() || ptr != text.data() + text.size() || after < 0) {
            ReplyError(res, 400, "after must be a job id (the \"next\" of the previous page)");
            return;
        }
        query.after = after;
    }
    if (req.has_param("order")) {
        const std::string order = req.get_param_value("order");
        if (order != "oldest" && order != "newest") {
            ReplyError(res, 400, "order must be oldest or newest");
            return;
        }
        query.order =
            order == "newest" ? service::JobOrder::kNewestFirst : service::JobOrder::kOldestFirst;
    }
    if (req.has_param("state")) {
        std::optional<service::JobState> state =
            service::ParseJobState(req.get_param_value("state"));
        if (!state) {
            ReplyError(res, 400, "state must be queued, running, paused, done, failed or canceled");
            return;
        }
        query.state = state;
    }
    Expected<service::JobPage> page = store.ListJobs(query);
    if (!page.ok()) return ReplyError(res, 500, page.status().message());
    const service::FarmStatus latest = status.Latest();
    Json jobs = Json::array();
    for (const service::JobSummary& job : page->jobs) {
        jobs.push_back(JobToJson(job, FindActivity(latest, job.id)));
    }
    ReplyJson(res, 200, {{"jobs", jobs}, {"next", page->next ? Json(*page->next) : Json()}});
}

void HttpApi::Impl::SubmitJob(const httplib::Request& req, httplib::Response& res,
                              const httplib::ContentReader& reader) {
    Body body = ReadBody(req, reader, options.maxJsonBytes);
    if (RefuseBody(body, options.maxJsonBytes, res)) return;
    Expected<Json> json = ParseJsonBody(body.bytes);
    if (!json.ok()) return ReplyError(res, 400, json.status().message());
    CheckedSubmission checked = CheckSubmission(*json, store);
    if (!checked.job) {
        Json error = {{"error", checked.error}};
        if (checked.httpStatus == 409) error["missing"] = checked.missing;
        return ReplyJson(res, checked.httpStatus, error);
    }
    Expected<service::JobId> id = store.CreateJob(*checked.job);
    if (!id.ok()) {
        // A blob can go between the check and the insert only if something removed it.
        return ReplyError(res, 500, id.status().message());
    }
    spdlog::info("api: job {} created by {} ({} tiles)", *id, req.remote_addr,
                 checked.job->tileCount);
    Changed(*id, "created");
    ReplyJob(res, *id, 201, false);
}

void HttpApi::Impl::ChangeState(const httplib::Request& req, httplib::Response& res) {
    std::optional<service::JobId> id = JobIdOf(req);
    if (!id) return ReplyError(res, 404, "no such job");
    const std::string verb = req.matches[2].str();
    const service::JobState to = verb == "pause"    ? service::JobState::kPaused
                                 : verb == "resume" ? service::JobState::kQueued
                                                    : service::JobState::kCanceled;
    const std::string done = verb == "pause" ? "paused" : verb == "resume" ? "resumed" : "canceled";
    Expected<service::Outcome> outcome =
        store.SetState(*id, to, done + " through the API from " + req.remote_addr);
    if (!outcome.ok()) return ReplyError(res, 500, outcome.status().message());
    switch (*outcome) {
        case service::Outcome::kUnknownJob:
            return ReplyError(res, 404, "no job " + std::to_string(*id));
        case service::Outcome::kRefused: {
            Expected<std::optional<service::Job>> job = store.GetJob(*id);
            const std::string state =
                job.ok() && job->has_value()
                    ? std::string(service::JobStateName((*job)->summary.state))
                    : "in a state that does not allow it";
            return ReplyError(res, 409,
                              "job " + std::to_string(*id) + " is " + state + ": cannot " + verb);
        }
        case service::Outcome::kApplied:
            Changed(*id, done);
            break;
        case service::Outcome::kNoChange:
            break;
    }
    ReplyJob(res, *id, 200, false);
}

void HttpApi::Impl::ChangePriority(const httplib::Request& req, httplib::Response& res,
                                   const httplib::ContentReader& reader) {
    std::optional<service::JobId> id = JobIdOf(req);
    Body body = ReadBody(req, reader, options.maxJsonBytes);
    if (!id) return ReplyError(res, 404, "no such job");
    if (RefuseBody(body, options.maxJsonBytes, res)) return;
    Expected<Json> json = ParseJsonBody(body.bytes);
    if (!json.ok()) return ReplyError(res, 400, json.status().message());
    const Json* priority =
        json->is_object() && json->contains("priority") ? &(*json)["priority"] : nullptr;
    if (priority == nullptr || !priority->is_number_integer() ||
        (priority->is_number_unsigned() && priority->get<uint64_t>() > uint64_t(kMaxPriority)) ||
        (!priority->is_number_unsigned() &&
         (priority->get<int64_t>() < -kMaxPriority || priority->get<int64_t>() > kMaxPriority))) {
        return ReplyError(res, 400,
                          "the body must be {\"priority\": P}, P an integer from " +
                              std::to_string(-kMaxPriority) + " to " +
                              std::to_string(kMaxPriority));
    }
    const int64_t value = priority->get<int64_t>();
    Expected<service::Outcome> outcome = store.SetPriority(*id, value);
    if (!outcome.ok()) return ReplyError(res, 500, outcome.status().message());
    switch (*outcome) {
        case service::Outcome::kUnknownJob:
            return ReplyError(res, 404, "no job " + std::to_string(*id));
        case service::Outcome::kRefused:
            return ReplyError(
                res, 409,
                "job " + std::to_string(*id) + " is finished: its priority no longer changes");
        case service::Outcome::kApplied:
            Changed(*id, "priority " + std::to_string(value));
            break;
        case service::Outcome::kNoChange:
            break;
    }
    ReplyJob(res, *id, 200, false);
}

void HttpApi::Impl::JobImage(const httplib::Request& req, httplib::Response& res, bool preview) {
    std::optional<service::JobId> id = JobIdOf(req);
    if (!id) return ReplyError(res, 404, "no such job");
    std::string extension = ".png";
    image::Transfer transfer = image::Transfer::kSrgb;
    if (!preview) {
        if (req.has_param("format")) extension = "." + req.get_param_value("format");
        if (extension == ".jpeg" || extension == ".tiff") {
            extension = extension == ".jpeg" ? ".jpg" : ".tif";
        }
        if (!IsKnownImageExtension(extension)) {
            return ReplyError(res, 400, "format must be png, jpg, tif, exr, hdr, bmp, ppm or tga");
        }
        if (req.has_param("transfer")) {
            const std::string name = req.get_param_value("transfer");
            if (name != "srgb" && name != "linear") {
                return ReplyError(res, 400, "transfer must be srgb or linear");
            }
            transfer = name == "linear" ? image::Transfer::kLinear : image::Transfer::kSrgb;
        }
    }
    Expected<std::optional<service::Job>> job = store.GetJob(*id);
    if (!job.ok()) return ReplyError(res, 500, job.status().message());
    if (!job->has_value()) return ReplyError(res, 404, "no job " + std::to_string(*id));
    const service::JobSummary& summary = (*job)->summary;
    if (!preview && summary.state != service::JobState::kDone) {
        return ReplyJson(res, 409,
                         {{"error", "job " + std::to_string(*id) + " is " +
                                        std::string(service::JobStateName(summary.state)) +
                                        ": its image is ready when it is done"},
                          {"state", service::JobStateName(summary.state)}});
    }
    Expected<render::RenderSettings> settings = DecodeStoredSettings((*job)->settings);
    if (!settings.ok()) return ReplyError(res, 500, settings.status().message());
    // A frame can be gigabytes: only a few are assembled at once.
    SlotHold slot(imageSlots);
    if (!slot.held()) {
        res.set_header("Retry-After", "1");
        return ReplyError(res, 503, "images are being assembled for others: try again");
    }
    Expected<image::Image> image = preview ? AssemblePreview(store, *id, *settings)
                                           : AssembleFinalImage(store, *id, *settings);
    if (!image.ok()) return ReplyError(res, 500, image.status().message());
    Expected<std::string> bytes = EncodeImage(
        *image, extension, RenderOutputOptions((*job)->bundle.mainFile, *settings, transfer));
    if (!bytes.ok()) return ReplyError(res, 500, bytes.status().message());
    res.status = 200;
    res.set_header("Cache-Control", "no-store");
    res.set_content(*bytes, std::string(ImageContentType(extension)));  // httplib copies it
}

void HttpApi::Impl::MissingBlobs(const httplib::Request& req, httplib::Response& res,
                                 const httplib::ContentReader& reader) {
    Body body = ReadBody(req, reader, options.maxJsonBytes);
    if (RefuseBody(body, options.maxJsonBytes, res)) return;
    Expected<Json> json = ParseJsonBody(body.bytes);
    if (!json.ok()) return ReplyError(res, 400, json.status().message());
    const Json* hashes =
        json->is_object() && json->contains("hashes") ? &(*json)["hashes"] : nullptr;
    if (hashes == nullptr || !hashes->is_array() || hashes->size() > kMaxBundleFiles) {
        return ReplyError(res, 400,
                          "the body must be {\"hashes\": [...]}, at most " +
                              std::to_string(kMaxBundleFiles) + " of them");
    }
    std::vector<std::string> asked;
    asked.reserve(hashes->size());
    for (const Json& hash : *hashes) {
        if (!hash.is_string() || !service::IsBlobHash(hash.get_ref<const std::string&>())) {
            return ReplyError(res, 400, "each hash must be 64 lower-case hex digits (SHA-256)");
        }
        asked.push_back(hash.get<std::string>());
    }
    Expected<std::vector<std::string>> missing = store.MissingBlobs(asked);
    if (!missing.ok()) return ReplyError(res, 500, missing.status().message());
    ReplyJson(res, 200, {{"missing", *missing}});
}

void HttpApi::Impl::PutBlob(const httplib::Request& req, httplib::Response& res,
                            const httplib::ContentReader& reader) {
    const std::string hash = req.matches[1].str();
    Body body = ReadBody(req, reader, options.maxBlobBytes);
    if (RefuseBody(body, options.maxBlobBytes, res)) return;
    if (!service::IsBlobHash(hash)) {
        return ReplyError(res, 400, "a blob's name is its SHA-256: 64 lower-case hex digits");
    }
    if (service::BlobHash(body.bytes) != hash) {
        return ReplyError(
            res, 400, "the bytes' SHA-256 is " + service::BlobHash(body.bytes) + ", not " + hash);
    }
    Expected<service::BlobPut> put = store.PutBlob(body.bytes);
    if (!put.ok()) return ReplyError(res, 500, put.status().message());
    ReplyJson(res, put->stored ? 201 : 200,
              {{"hash", put->hash}, {"size", body.bytes.size()}, {"stored", put->stored}});
}

void HttpApi::Impl::Events(const httplib::Request& req, httplib::Response& res) {
    // Where to start: the reader's Last-Event-ID (EventSource sends it when it reconnects),
    // else ?after=N, else now (a new reader wants what happens next, not the backlog).
    std::optional<uint64_t> after;
    if (req.has_header("Last-Event-ID")) {
        after = ParseEventNumber(req.get_header_value("Last-Event-ID"));
    } else if (req.has_param("after")) {
        after = ParseEventNumber(req.get_param_value("after"));
        if (!after) return ReplyError(res, 400, "after must be an event number");
    }
    if (!after) after = status.LastSequence();
    if (!streamSlots.TryTake()) {
        res.set_header("Retry-After", "5");
        return ReplyError(res, 503,
                          "already " + std::to_string(options.maxEventStreams) +
                              " event streams open: try again later");
    }
    auto stream = std::make_shared<EventStream>(status, *after);
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Accel-Buffering", "no");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, stream](size_t, httplib::DataSink& sink) {
            if (stopping) {
                sink.done();
                return true;
            }
            const bool more = stream->WriteNext(
                [&](std::string_view text) { return sink.write(text.data(), text.size()); },
                kStreamPoll);
            if (!more) sink.done();
            return true;
        },
        [this](bool) { streamSlots.Give(); });
}

// 200 while the farm loop ticks and the store reads; else 503 and why. Anyone may ask (no
// token), so the answer names no job, file or path: the store's own message goes to the log.
void HttpApi::Impl::Health(httplib::Response& res) {
    using Clock = service::FarmStatusBoard::Clock;
    std::optional<double> sinceTick;
    if (const std::optional<Clock::time_point> tick = status.LastTick()) {
        sinceTick = std::chrono::duration<double>(Clock::now() - *tick).count();
    }
    const Json since = sinceTick ? Json(*sinceTick) : Json();
    const auto unhealthy = [&](const std::string& why) {
        ReplyJson(res, 503,
                  {{"status", "unavailable"}, {"error", why}, {"secondsSinceTick", since}});
    };
    if (!sinceTick) return unhealthy("the farm loop has not started");
    if (*sinceTick > options.loopStaleSeconds) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "the farm loop has not ticked for %.1f s (it ticks at least every 50 ms): "
                      "it is stuck or stopped",
                      *sinceTick);
        return unhealthy(text);
    }
    // One row of the jobs table: the file answers, not only the connection.
    service::JobQuery newest;
    newest.limit = 1;
    newest.order = service::JobOrder::kNewestFirst;
    if (Expected<service::JobPage> page = store.ListJobs(newest); !page.ok()) {
        spdlog::warn("api: health: the job store cannot be read: {}", page.status().message());
        return unhealthy("the job store cannot be read (the service's log says why)");
    }
    ReplyJson(res, 200, {{"status", "ok"}, {"secondsSinceTick", since}});
}

// The table of every path the server answers, one registration a route (the handlers are
// the methods above): long, but read whole it is the API at a glance, and cut up it would hide
// which paths exist.
void HttpApi::Impl::Routes() {
    server.set_pre_routing_handler(
        [this](const httplib::Request& req, httplib::Response& res) { return Admit(req, res); });
    server.Get("/api/jobs",
               [this](const httplib::Request& req, httplib::Response& res) { ListJobs(req, res); });
    server.Post("/api/jobs",
                [this](const httplib::Request& req, httplib::Response& res,
                       const httplib::ContentReader& reader) { SubmitJob(req, res, reader); });
    server.Get(R"(/api/jobs/(\d+))", [this](const httplib::Request& req, httplib::Response& res) {
        std::optional<service::JobId> id = JobIdOf(req);
        if (!id) return ReplyError(res, 404, "no such job");
        ReplyJob(res, *id, 200, true);
    });
    server.Post(R"(/api/jobs/(\d+)/(pause|resume|cancel))",
                [this](const httplib::Request& req, httplib::Response& res,
                       const httplib::ContentReader& reader) {
                    // Any body is read (bounded) and ignored.
                    if (RefuseBody(ReadBody(req, reader, options.maxJsonBytes),
                                   options.maxJsonBytes, res)) {
                        return;
                    }
                    ChangeState(req, res);
                });
    server.Put(R"(/api/jobs/(\d+)/priority)",
               [this](const httplib::Request& req, httplib::Response& res,
                      const httplib::ContentReader& reader) { ChangePriority(req, res, reader); });
    server.Get(
        R"(/api/jobs/(\d+)/preview\.png)",
        [this](const httplib::Request& req, httplib::Response& res) { JobImage(req, res, true); });
    server.Get(
        R"(/api/jobs/(\d+)/image)",
        [this](const httplib::Request& req, httplib::Response& res) { JobImage(req, res, false); });
    server.Post("/api/blobs/missing",
                [this](const httplib::Request& req, httplib::Response& res,
                       const httplib::ContentReader& reader) { MissingBlobs(req, res, reader); });
    server.Put(R"(/api/blobs/([^/]*))",
               [this](const httplib::Request& req, httplib::Response& res,
                      const httplib::ContentReader& reader) { PutBlob(req, res, reader); });
    server.Get("/api/workers", [this](const httplib::Request&, httplib::Response& res) {
        Json workers = Json::array();
        for (const service::WorkerStatus& w : status.Latest().workers) {
            workers.push_back(WorkerToJson(w));
        }
        ReplyJson(res, 200, {{"workers", workers}});
    });
    server.Get("/api/events",
               [this](const httplib::Request& req, httplib::Response& res) { Events(req, res); });
    server.Get(kHealthPath, [this](const httplib::Request&, httplib::Response& res) {
        res.set_header("Cache-Control", "no-store");
        Health(res);
    });
    const auto dashboard = [](const httplib::Request& req, httplib::Response& res) {
        const std::optional<web::Asset> asset = web::DashboardAsset(req.path);
        if (!asset) return ReplyError(res, 404, "no such file: " + farm::PeerText(req.path));
        // The page loads nothing from elsewhere, and no other site may frame it (a click on
        // its buttons from another page would be a change the user did not mean).
        res.set_header("Content-Security-Policy",
                       "default-src 'self'; img-src 'self' blob: data:; frame-ancestors 'none'");
        res.set_header("X-Content-Type-Options", "nosniff");
        res.set_header("Cache-Control", "no-cache");
        res.set_content(std::string(asset->bytes), std::string(asset->contentType));
    };
    server.Get("/", dashboard);
    server.Get(R"(/dashboard/.*)", dashboard);
    server.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
        Expected<std::map<service::JobState, int64_t>> counts = store.CountJobsByState();
        if (!counts.ok()) return ReplyError(res, 500, counts.status().message());
        res.set_content(PrometheusMetrics(*counts, status.Latest()),
                        "text/plain; version=0.0.4; charset=utf-8");
    });
    // Every other answer httplib makes itself (no route: 404; a body over the limit: 413; a
    // malformed request: 400) gets the API's JSON error body too.
    server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty()) return;
        const std::string message =
            res.status == 404   ? "no route " + req.method + " " + farm::PeerText(req.path)
            : res.status == 413 ? std::string("the body is too large")
                                : "HTTP status " + std::to_string(res.status);
        ReplyError(res, res.status, message);
    });
    server.set_exception_handler([](const httplib::Request& req, httplib::Response& res,
                                    const std::exception_ptr& error) {
        std::string what = "unknown";
        try {
            if (error) std::rethrow_exception(error);
        } catch (const std::exception& e) {
            what = e.what();
        } catch (...) {
        }
        spdlog::error("api: {} {}: {}", req.method, farm::PeerText(req.path), farm::PeerText(what));
        ReplyError(res, 500, "internal error: " + farm::PeerText(what));
    });
    server.set_logger([](const httplib::Request& req, const httplib::Response& res) {
        spdlog::debug("api: {} {} {} from {}", farm::PeerText(req.method), farm::PeerText(req.path),
                      res.status, req.remote_addr);
    });
}

HttpApi::HttpApi(service::JobStore& store, service::FarmStatusBoard& status, HttpApiOptions options,
                 std::function<void()> onJobsChanged)
    : impl_(std::make_unique<Impl>(store, status, std::move(options), std::move(onJobsChanged))) {}

HttpApi::~HttpApi() { Stop(); }

Status HttpApi::Start() {
    Impl& s = *impl_;
    const std::string where = s.options.host + ":" + std::to_string(s.options.port);
    if (s.thread.joinable()) return Status::Error("HTTP API on " + where + ": already started");
    if (!IsLoopbackHost(s.options.host) && s.options.token.empty()) {
        return Status::Error("HTTP API on " + where +
                             ": a host other than loopback needs a token (--http-token FILE)");
    }
    const size_t threads = size_t(std::max(2, s.options.threads));
    s.server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
    s.server.set_payload_max_length(std::max(s.options.maxBlobBytes, s.options.maxJsonBytes));
    // httplib's default adds SO_REUSEPORT, which lets a second service bind the same port and
    // take half its connections: only SO_REUSEADDR (a restart need not wait out TIME_WAIT).
    s.server.set_socket_options([](socket_t sock) {
        int yes = 1;
        ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    // httplib writes a reply's header and body apart; with Nagle on, the body waits for the
    // client's delayed ACK of the header, 40 ms on Linux, on every request of a kept-alive
    // connection (a browser's, the benchmarks'). Accepted sockets inherit it from this one.
    s.server.set_tcp_nodelay(true);
    // Idle keep-alive connections hold a thread: let them go soon, and so bound Stop.
    s.server.set_keep_alive_timeout(1);
    s.server.set_read_timeout(10);
    s.server.set_write_timeout(10);
    s.Routes();
    if (s.options.port == 0) {
        s.port = s.server.bind_to_any_port(s.options.host);
        if (s.port <= 0) return Status::Error("HTTP API: cannot bind " + where);
    } else {
        if (!s.server.bind_to_port(s.options.host, s.options.port)) {
            return Status::Error("HTTP API: cannot bind " + where +
                                 " (in use, or not an address of this machine)");
        }
        s.port = s.options.port;
    }
    s.thread = std::thread([&s] { s.server.listen_after_bind(); });
    // Stop() before the loop runs would find nothing to stop and then wait for it for ever.
    for (int i = 0; i < 2000 && !s.server.is_running(); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    spdlog::info("api: serving on {}:{}", s.options.host, s.port);
    return Status::Ok();
}

int HttpApi::Port() const { return impl_->port; }

void HttpApi::Stop() {
    Impl& s = *impl_;
    if (!s.thread.joinable()) return;
    s.stopping = true;
    s.server.stop();
    s.thread.join();
}

}  // namespace rayfarm::api
