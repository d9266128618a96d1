#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "common/net/curve_key_files.h"

namespace rayfarm::cli {
namespace {

int RunKeygen(const std::string& name) {
    // Refusing to overwrite a key is the command line asking for the wrong thing (2); any other
    // failure is a file that could not be written (4). The library refuses either way.
    std::error_code ignored;
    const bool exists = std::filesystem::exists(name + ".key", ignored) ||
                        std::filesystem::exists(name + ".pub", ignored);
    Expected<net::WrittenKeyPair> written = net::WriteNewKeyPair(name);
    if (!written) {
        std::fprintf(stderr, "rayfarm: error: %s\n", written.status().message().c_str());
        return exists ? kExitUsage : kExitWrite;
    }
    std::printf(
        "wrote %s (the secret key, mode 0600: keep it on this machine only)\n"
        "wrote %s (the public key: %s)\n",
        written->secretPath.c_str(), written->publicPath.c_str(), written->publicKey.z85().c_str());
    return 0;
}

}  // namespace

void RegisterKeygenCommand(CLI::App& app, int& exitCode) {
    auto name = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand(
        "keygen",
        "Make a CURVE key pair for the farm: NAME.key (secret, mode 0600) and NAME.pub. The "
        "coordinator takes --key coordinator.key and an --authorized-workers directory of "
        "worker .pub files; a worker takes --key worker.key and --coordinator-key "
        "coordinator.pub. Existing files are never overwritten (exit 2)");
    cmd->add_option("-o,--output", *name, "NAME: the files written are NAME.key and NAME.pub")
        ->required();
    cmd->callback([name, &exitCode] { exitCode = RunKeygen(*name); });
}

}  // namespace rayfarm::cli
