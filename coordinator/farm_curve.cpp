#include <filesystem>
#include <fstream>

#include "common/net/curve_key_files.h"
#include "common/net/curve_sockets.h"
#include "common/util/log.h"
#include "coordinator/farm_coordinator.h"

// CURVE on the coordinator's socket: fail closed on a network endpoint without keys, start the
// authenticator before anything binds, and give the local workers a key of their own.

namespace rayfarm::coordinator {
namespace {

// The name the coordinator's own local workers are admitted under: "local/w1", ...
constexpr const char* kLocalWorkerKeyName = "local";

std::string HowToMakeKeys() {
    return "make keys with `rayfarm keygen -o coordinator` and, for each worker, `rayfarm "
           "keygen -o NAME` on its machine, with NAME.pub copied into a directory of "
           "authorized workers; then render with --key coordinator.key --authorized-workers "
           "DIR and start each worker with --key NAME.key --coordinator-key coordinator.pub "
           "(or say --insecure on a network you trust)";
}

bool IsNetworkEndpoint(const std::string& endpoint) {
    return !endpoint.empty() && endpoint.rfind("ipc://", 0) != 0;
}

}  // namespace

Status Coordinator::StartCurve() {
    if (options_.keyFile.empty() != options_.authorizedWorkersDir.empty()) {
        return Status::Error(
            "--key and --authorized-workers go together: the coordinator's secret key and the "
            "directory of the workers' public keys it admits; " +
            HowToMakeKeys());
    }
    if (options_.keyFile.empty()) {
        if (!IsNetworkEndpoint(options_.listen)) return Status::Ok();
        if (!options_.insecure) {
            return Status::Error("--listen " + options_.listen +
                                 " without --key would give the scene to anyone who reaches "
                                 "the port and take tiles from them; " +
                                 HowToMakeKeys());
        }
        spdlog::warn(
            "farm: --insecure: {} is neither encrypted nor authenticated; anyone who reaches "
            "it gets the scene and can send tiles",
            options_.listen);
        return Status::Ok();
    }

    Expected<net::CurveKeyPair> keys = net::ReadSecretKeyFile(options_.keyFile);
    if (!keys) return keys.status();
    std::map<std::string, net::CurveKey> alsoAdmitted;
    if (options_.localWorkers > 0 && !privateDir_.path().empty()) {
        // A throw-away pair in the 0700 folder, admitted in memory only: the local workers need
        // no key of the user's, and nothing is written into the user's allow-list.
        const std::filesystem::path dir(privateDir_.path());
        Expected<net::WrittenKeyPair> local =
            net::WriteNewKeyPair((dir / kLocalWorkerKeyName).string());
        if (!local) return local.status();
        const std::string coordinatorPub = (dir / "coordinator.pub").string();
        std::ofstream(coordinatorPub) << keys->publicKey.z85() << "\n";
        if (!net::ReadPublicKeyFile(coordinatorPub).ok()) {
            return Status::Error("cannot write " + coordinatorPub + " for the local workers");
        }
        alsoAdmitted.emplace(kLocalWorkerKeyName, local->publicKey);
        localWorkerCurveArgs_ = {"--key", local->secretPath, "--coordinator-key", coordinatorPub};
    }
    Expected<std::unique_ptr<net::ZapAuthenticator>> authenticator = net::ZapAuthenticator::Start(
        context_, options_.authorizedWorkersDir, std::move(alsoAdmitted));
    if (!authenticator) return authenticator.status();
    authenticator_ = std::move(*authenticator);
    net::MakeCurveServer(router_, *keys);
    spdlog::info("farm: render {}: CURVE with key {}; workers admitted from {}", Short(),
                 keys->publicKey.Abbreviated(), options_.authorizedWorkersDir);
    return Status::Ok();
}

}  // namespace rayfarm::coordinator
