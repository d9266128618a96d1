#pragma once

#include <cstddef>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include "service/job_store.h"

namespace rayfarm::coordinator {

// What the service's loop learned of a bundle by parsing it, kept by the bundle's manifest, so
// that a job of a bundle it has parsed before (the same scene submitted again) is put on the
// board without parsing its scene again: the coordinator parses a scene only to count its
// lights, which its results are checked against. The key is every file's name and SHA-256
// (the store keeps blobs by it), the main file and the format: the same key is the same bytes.
// Bounded: beyond kKept bundles the oldest remembered goes first. Not thread-safe: the loop's.
class ParsedBundles {
public:
    static constexpr size_t kKept = 256;

    static std::string KeyOf(const service::BundleManifest& manifest);

    // The lights of the bundle, when it was remembered.
    std::optional<size_t> LightsOf(const std::string& key) const;
    void Remember(const std::string& key, size_t lights);
    size_t size() const { return lights_.size(); }

private:
    std::map<std::string, size_t> lights_;
    std::deque<std::string> order_;  // oldest first
};

}  // namespace rayfarm::coordinator
