#include "trade/reference_cache.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/net/hash.h"
#include "common/render/local_renderer.h"

namespace rayfarm::trade {
namespace {

namespace fs = std::filesystem;

std::string HexDigest(uint64_t value) {
    char buffer[17];
    std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(value));
    return buffer;
}

Expected<std::string> ReadBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status::Error(path + ": cannot read");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return bytes.str();
}

Expected<image::Image> RenderReference(const std::string& cachePath, const std::string& scenePath,
                                       const render::World& world,
                                       const render::RenderSettings& reference, int threads,
                                       bool quiet) {
    if (!quiet) {
        std::printf("reference: rendering %s ...\n", reference.Describe().c_str());
        std::fflush(stdout);
    }
    render::RenderOutput out = render::RenderLocal(world, reference, threads);
    image::WriteOptions write;
    write.metadata["rayfarm:scene"] = scenePath;
    write.metadata["rayfarm:settings"] = reference.Describe();
    RAYFARM_RETURN_IF_ERROR(image::WriteImage(cachePath, out.image, write));
    if (!quiet) {
        std::printf("reference: %.1f s, %llu rays -> %s\n", out.seconds,
                    static_cast<unsigned long long>(out.rays.total()), cachePath.c_str());
    }
    return std::move(out.image);
}

}  // namespace

render::RenderSettings ReferenceSettings(const render::RenderSettings& base,
                                         const ReferenceQuality& quality) {
    render::RenderSettings reference = base;
    reference.samplesPerAxis = quality.samplesPerAxis;
    reference.lightSamples = quality.lightSamples;
    reference.maxDepth = quality.maxDepth;
    reference.seed = base.seed + 0x9e3779b97f4a7c15ULL;  // the golden ratio's 64-bit fraction
    return reference;
}

Expected<std::string> ReferenceCachePath(const std::string& outDir, const std::string& scenePath,
                                         const std::vector<std::string>& filesRead,
                                         const render::RenderSettings& reference) {
    net::Fnv1a64 hash;
    for (const std::string& path : filesRead) {
        Expected<std::string> bytes = ReadBytes(path);
        if (!bytes) return bytes.status();
        hash.UpdateField(path);
        hash.UpdateField(*bytes);
    }
    hash.UpdateField(reference.Describe());
    const std::string stem = fs::path(scenePath).stem().string();
    return (fs::path(outDir) / (stem + "_reference_" + HexDigest(hash.digest()) + ".exr")).string();
}

Expected<image::Image> LoadOrRenderReference(const std::string& cachePath,
                                             const std::string& scenePath,
                                             const render::World& world,
                                             const render::RenderSettings& reference, int threads,
                                             bool quiet) {
    if (!fs::exists(cachePath)) {
        return RenderReference(cachePath, scenePath, world, reference, threads, quiet);
    }
    Expected<image::Image> cached = image::ReadImage(cachePath);
    if (cached && !quiet) std::printf("reference: %s (cached)\n", cachePath.c_str());
    return cached;
}

}  // namespace rayfarm::trade
