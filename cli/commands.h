#pragma once

#include <CLI/CLI.hpp>

namespace rayfarm::cli {

// Each subcommand of `rayfarm` registers its flags and sets `exitCode` when it runs.
void RegisterRenderCommand(CLI::App& app, int& exitCode);
void RegisterCompareCommand(CLI::App& app, int& exitCode);
void RegisterConvertCommand(CLI::App& app, int& exitCode);
void RegisterTradeCommand(CLI::App& app, int& exitCode);
void RegisterKeygenCommand(CLI::App& app, int& exitCode);
void RegisterBundleCommand(CLI::App& app, int& exitCode);
void RegisterServeCommand(CLI::App& app, int& exitCode);
void RegisterTraceCommand(CLI::App& app, int& exitCode);
// The clients of a rayfarm service (rayfarm serve): submit, wait, jobs, pause, resume,
// cancel, priority.
void RegisterSubmitCommand(CLI::App& app, int& exitCode);
void RegisterWaitCommand(CLI::App& app, int& exitCode);
void RegisterJobCommands(CLI::App& app, int& exitCode);

}  // namespace rayfarm::cli
