#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "coordinator/farm.h"

namespace rayfarm::cli {

// The coordinator's CURVE flags (coordinator::FarmOptions documents them), the same for a
// farm render and for `serve`.
struct CurveKeyFlags {
    std::string key;                // --key: the coordinator's secret key file
    std::string authorizedWorkers;  // --authorized-workers: a directory of NAME.pub files
    bool insecure = false;          // --insecure

    void ApplyTo(coordinator::FarmOptions& options) const;
};

// Declares --key, --authorized-workers and --insecure on `cmd`; `scope` starts each help text
// ("farm renders: " where the verb also renders without a farm).
void AddCurveKeyFlags(CLI::App& cmd, CurveKeyFlags& flags, const std::string& scope);

}  // namespace rayfarm::cli
