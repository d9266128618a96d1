// rayfarm jobs, pause, resume, cancel, priority: one request each to the service's API.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/service_client.h"

namespace rayfarm::cli {
namespace {

// A job id that is not there, a move its state refuses: the user's mistake; else the service's.
int FailReply(const Reply& reply) {
    const bool usersMistake = reply.status == 400 || reply.status == 404 || reply.status == 409;
    return Fail(reply.ErrorMessage(), usersMistake ? kExitUsage : kExitFarm);
}

std::string JobLine(const nlohmann::json& job) {
    char line[512];
    std::snprintf(line, sizeof line, "%6lld  %-8s %8lld  %6lld/%-6lld  %s  (%s)\n",
                  static_cast<long long>(job.value("id", int64_t(0))),
                  job.value("state", std::string()).c_str(),
                  static_cast<long long>(job.value("priority", int64_t(0))),
                  static_cast<long long>(job.value("tilesDone", int64_t(0))),
                  static_cast<long long>(job.value("tileCount", int64_t(0))),
                  job.value("name", std::string()).c_str(),
                  job.value("owner", std::string()).c_str());
    return line;
}

struct JobsFlags {
    std::string server;
    std::string state;
};

int RunJobs(const JobsFlags& flags) {
    Expected<ServiceClient> client = ServiceClient::Connect(ServerUrl(flags.server));
    if (!client.ok()) return Fail(client.status().message(), kExitUsage);
    std::fputs("    ID  STATE    PRIORITY   TILES          NAME  (OWNER)\n", stdout);
    std::string after;
    while (true) {
        std::string path = "/api/jobs?limit=1000";
        if (!flags.state.empty()) path += "&state=" + flags.state;
        if (!after.empty()) path += "&after=" + after;
        Expected<Reply> reply = client->Get(path);
        if (!reply.ok()) return Fail(reply.status().message(), kExitFarm);
        if (reply->status != 200) return FailReply(*reply);
        const nlohmann::json page = reply->Json();
        if (!page.is_object() || !page.contains("jobs") || !page["jobs"].is_array()) {
            return Fail("the service's job list is not {\"jobs\": [...]}", kExitFarm);
        }
        for (const nlohmann::json& job : page["jobs"]) std::fputs(JobLine(job).c_str(), stdout);
        if (!page.contains("next") || !page["next"].is_number_integer()) break;
        after = std::to_string(page["next"].get<int64_t>());
    }
    return kExitDone;
}

struct JobFlags {
    int64_t job = 0;
    int64_t priority = 0;
    std::string server;
};

// POST /api/jobs/JOB/VERB (or PUT .../priority) and the job's new line.
int RunChange(const JobFlags& flags, const std::string& verb) {
    Expected<ServiceClient> client = ServiceClient::Connect(ServerUrl(flags.server));
    if (!client.ok()) return Fail(client.status().message(), kExitUsage);
    const std::string path = "/api/jobs/" + std::to_string(flags.job) + "/" + verb;
    Expected<Reply> reply =
        verb == "priority" ? client->Put(path, nlohmann::json{{"priority", flags.priority}}.dump())
                           : client->Post(path, "");
    if (!reply.ok()) return Fail(reply.status().message(), kExitFarm);
    if (reply->status != 200) return FailReply(*reply);
    std::fputs(JobLine(reply->Json()).c_str(), stdout);
    return kExitDone;
}

void RegisterChange(CLI::App& app, int& exitCode, const std::string& verb,
                    const std::string& help) {
    auto flags = std::make_shared<JobFlags>();
    CLI::App* cmd = app.add_subcommand(verb, help);
    cmd->add_option("job", flags->job, "the job's id")->required()->check(CLI::PositiveNumber);
    if (verb == "priority") {
        cmd->add_option("priority", flags->priority, "the new priority; higher is served first")
            ->required()
            ->check(CLI::Range(int64_t(-1000000000), int64_t(1000000000)));
    }
    AddServerFlag(*cmd, flags->server);
    cmd->callback([flags, verb, &exitCode] { exitCode = RunChange(*flags, verb); });
}

}  // namespace

void RegisterJobCommands(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<JobsFlags>();
    CLI::App* jobs = app.add_subcommand("jobs", "List the jobs of a rayfarm service");
    jobs->add_option("--state", flags->state, "only jobs in this state")
        ->check(CLI::IsMember({"queued", "running", "paused", "done", "failed", "canceled"}));
    AddServerFlag(*jobs, flags->server);
    jobs->callback([flags, &exitCode] { exitCode = RunJobs(*flags); });
    RegisterChange(app, exitCode, "pause", "Pause a job of a rayfarm service (keeps its tiles)");
    RegisterChange(app, exitCode, "resume", "Resume a paused job of a rayfarm service");
    RegisterChange(app, exitCode, "cancel", "Cancel a job of a rayfarm service");
    RegisterChange(app, exitCode, "priority", "Change a job's priority on a rayfarm service");
}

}  // namespace rayfarm::cli
