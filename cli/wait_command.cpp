#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/job_wait.h"
#include "cli/service_client.h"

namespace rayfarm::cli {
namespace {

struct WaitFlags {
    int64_t job = 0;
    std::string output;
    std::string transfer = "srgb";
    std::string server;
    bool quiet = false;
};

int RunWait(const WaitFlags& flags) {
    if (Status s = CheckImageOutput(flags.output); !s.ok()) {
        std::fprintf(stderr, "rayfarm: error: %s\n", s.message().c_str());
        return kExitUsage;
    }
    Expected<ServiceClient> client = ServiceClient::Connect(ServerUrl(flags.server));
    if (!client.ok()) {
        std::fprintf(stderr, "rayfarm: error: %s\n", client.status().message().c_str());
        return kExitUsage;
    }
    return WaitForJob(
        *client, flags.job, flags.output,
        flags.transfer == "linear" ? image::Transfer::kLinear : image::Transfer::kSrgb,
        flags.quiet);
}

}  // namespace

void RegisterWaitCommand(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<WaitFlags>();
    CLI::App* cmd = app.add_subcommand(
        "wait",
        "Wait for a job of a rayfarm service and write its image (exit 5 if it failed "
        "or was canceled)");
    cmd->add_option("job", flags->job, "the job's id")->required()->check(CLI::PositiveNumber);
    cmd->add_option("-o,--output", flags->output,
                    "the image to write; format by extension: .png .jpg .tif .exr .hdr")
        ->required();
    cmd->add_option("--transfer", flags->transfer,
                    "8/16-bit outputs: srgb (display-ready) or linear, as render's")
        ->capture_default_str()
        ->check(CLI::IsMember({"srgb", "linear"}));
    AddServerFlag(*cmd, flags->server);
    cmd->add_flag("-q,--quiet", flags->quiet, "no progress");
    cmd->callback([flags, &exitCode] { exitCode = RunWait(*flags); });
}

}  // namespace rayfarm::cli
