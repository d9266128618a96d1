#pragma once

#include <string>

namespace rayfarm::cli {

// Who `rayfarm submit` says submitted a job when --owner is not given: `userVariable` (the
// value of $USER, or null when it is unset) when it is not empty, else the name of this
// process's user in the password database, else "unknown"; never empty, so every job names
// someone (cron jobs, containers and `env -i` run without $USER).
std::string DefaultOwner(const char* userVariable);

}  // namespace rayfarm::cli
