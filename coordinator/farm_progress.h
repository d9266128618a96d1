#pragma once

#include <cstdio>
#include <string>

#include "common/image/image.h"
#include "common/util/stopwatch.h"
#include "coordinator/farm.h"

namespace rayfarm::coordinator {

// One line of progress: "[#####-----] 45/108 tiles 42%  3 workers  12.5 tiles/s  ETA 5s
// (w1 4.1/s, w2 4.3/s, w3 4.1/s)". `width` bounds the per-worker list on a terminal.
std::string FormatProgress(const FarmProgress& progress, size_t width);

// Progress on stderr: a bar redrawn in place when stderr is a terminal, a plain line every
// few seconds otherwise (logs and CI keep a readable record).
class ProgressPrinter {
public:
    ProgressPrinter(bool enabled, std::FILE* out);
    void Update(const FarmProgress& progress);
    void Finish(const FarmProgress& progress);

private:
    bool enabled_;
    bool tty_;
    std::FILE* out_;
    util::Stopwatch sinceLine_;
    int lastDone_ = -1;
    bool drawn_ = false;
};

// Writes the partial image to `path` through a temporary file renamed over it, so a viewer
// never sees half a file; `note` ("12/40 tiles") goes into its metadata. Failures are logged
// as warnings: a preview never stops a render.
void WritePreview(const std::string& path, const image::Image& preview, const std::string& note);

}  // namespace rayfarm::coordinator
