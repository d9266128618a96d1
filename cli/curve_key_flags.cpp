#include "cli/curve_key_flags.h"

namespace rayfarm::cli {

void CurveKeyFlags::ApplyTo(coordinator::FarmOptions& options) const {
    options.keyFile = key;
    options.authorizedWorkersDir = authorizedWorkers;
    options.insecure = insecure;
}

void AddCurveKeyFlags(CLI::App& cmd, CurveKeyFlags& flags, const std::string& scope) {
    cmd.add_option("--key", flags.key,
                   scope +
                       "the coordinator's CURVE secret key (rayfarm keygen -o coordinator); "
                       "encrypts and authenticates every worker connection");
    cmd.add_option("--authorized-workers", flags.authorizedWorkers,
                   scope +
                       "with --key, a directory of the admitted workers' NAME.pub files, read "
                       "again at every connection, every 2 s and on SIGHUP for those connected");
    cmd.add_flag("--insecure", flags.insecure,
                 scope +
                     "allow --listen on a network endpoint without --key (anyone who reaches it "
                     "gets the scenes and can send tiles)");
}

}  // namespace rayfarm::cli
