#pragma once

// Where a file is written before it is renamed into place, shared by the PNG writer and the
// OpenImageIO module so that both keep the same guarantee: a failed write leaves no partial
// file under the target's name.

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>

namespace rayfarm::image {

// A name in the same folder as `path` (so that the rename is atomic and never crosses file
// systems), hidden, unique per process and call, and ending in the same extension in case a
// format plugin looks at it. The counter is per binary (the module has its own), which is
// enough: the two never write the same format, so never the same target name.
inline std::string TemporaryPathFor(const std::string& path) {
    static std::atomic<unsigned long> counter{0};
    const std::filesystem::path target(path);
    const std::string name = "." + target.filename().string() + ".tmp-" +
                             std::to_string(::getpid()) + "-" + std::to_string(counter++) +
                             target.extension().string();
    return (target.parent_path() / name).string();
}

}  // namespace rayfarm::image
