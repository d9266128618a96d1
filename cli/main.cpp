// rayfarm: the user's front — render a scene (in this process or on a farm), compare images,
// convert scenes, make the farm's CURVE keys, pack a scene into one bundle file, trace one
// sample's rays at a pixel.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/typo_hints.h"
#include "common/util/log.h"

namespace {

int Main(int argc, char** argv) {
    CLI::App app{"rayfarm: a stochastic ray tracer and the render farm that runs it"};
    app.require_subcommand(1);
    app.footer(rayfarm::cli::kExitCodeTable);
    std::string logLevel = "warn";
    app.add_option("--log-level", logLevel, "trace, debug, info, warn or error")
        ->capture_default_str()
        ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
    int exitCode = 0;
    rayfarm::cli::RegisterRenderCommand(app, exitCode);
    rayfarm::cli::RegisterCompareCommand(app, exitCode);
    rayfarm::cli::RegisterConvertCommand(app, exitCode);
    rayfarm::cli::RegisterTradeCommand(app, exitCode);
    rayfarm::cli::RegisterKeygenCommand(app, exitCode);
    rayfarm::cli::RegisterBundleCommand(app, exitCode);
    rayfarm::cli::RegisterServeCommand(app, exitCode);
    rayfarm::cli::RegisterTraceCommand(app, exitCode);
    rayfarm::cli::RegisterSubmitCommand(app, exitCode);
    rayfarm::cli::RegisterWaitCommand(app, exitCode);
    rayfarm::cli::RegisterJobCommands(app, exitCode);
    app.parse_complete_callback([&] { rayfarm::util::InitLogging(logLevel.c_str()); });
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help
        // Every error of the parser in the one form the verbs' own errors take.
        const std::optional<std::string> typo = rayfarm::cli::DescribeUnknownWord(app);
        std::fprintf(stderr, "rayfarm: error: %s\nRun with --help for more information.\n",
                     typo ? typo->c_str() : e.what());
        // CLI11's own codes (105-109) say which parser rule fired, not what the user should do.
        return rayfarm::cli::kExitUsage;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rayfarm: error: %s\n", e.what());
        return rayfarm::cli::kExitUsage;
    }
    return exitCode;
}

}  // namespace

// An exception that escapes Main (a flag CLI11 refuses to register) is caught here, once.
int main(int argc, char** argv) {
    try {
        return Main(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rayfarm: error: %s\n", e.what());
        return rayfarm::cli::kExitUsage;
    }
}
