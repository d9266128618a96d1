#pragma once

#include <string>
#include <vector>

#include "proto/rayfarm.pb.h"

namespace rayfarm::coordinator {

// A worker's hello, judged: whether it may join, and what may make its pixels differ.

// Why a worker must be refused (another protocol version: both are named), or "" when it may
// join.
std::string RefusalOf(const proto::Hello& hello);

// What may make the samples of worker `id` differ from the coordinator's own in the last bits
// (another build, another variant of the C library's math code): one warning each, or none.
std::vector<std::string> DifferencesOf(const std::string& id, const proto::Hello& hello);

// "host pid 1234", for log lines.
std::string WhereFrom(const proto::Hello& hello);

}  // namespace rayfarm::coordinator
