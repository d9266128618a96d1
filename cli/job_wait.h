#pragma once

#include <string>

#include "cli/service_client.h"
#include "common/image/transfer.h"

namespace rayfarm::cli {

// Waits for a job of the service to finish, with the progress bar, then writes its final image
// to `output` (format by extension, as `rayfarm render` writes it: the same bytes for the same
// scene and settings). Returns the exit code after saying why on stderr: kExitDone; kExitFarm
// when the job failed or was canceled, or the service cannot be reached; kExitUsage for an
// unknown job; kExitWrite when the image cannot be written.
int WaitForJob(ServiceClient& client, int64_t job, const std::string& output,
               image::Transfer transfer, bool quiet);

// Checks before any work that `output` has an image extension and can be written (kExitUsage).
Status CheckImageOutput(const std::string& output);

}  // namespace rayfarm::cli
