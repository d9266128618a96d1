#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "common/farm/bundle.h"
#include "common/render/world.h"

namespace rayfarm::worker {

// A scene bundle the coordinator sent, and the World built from it on first use. Render
// threads share it through the jobs that name it.
class CachedBundle {
public:
    CachedBundle(std::string hash, farm::SceneBundle bundle)
        : hash_(std::move(hash)), bundle_(std::move(bundle)) {}

    const std::string& hash() const { return hash_; }
    const farm::SceneBundle& bundle() const { return bundle_; }

    // Builds the World exactly as a local render does, over the bundle's bytes, once: the
    // first caller builds while the others wait for it. Returns the seconds the build took
    // when this very call built it (whether or not it succeeded), nullopt when it was built
    // before. Safe to call from several threads.
    std::optional<double> BuildWorldOnce();

    // After BuildWorldOnce: the World, or null when the scene cannot be loaded (error() says
    // why).
    const render::World* world() const { return world_.get(); }
    const std::string& error() const { return error_; }

private:
    void BuildWorld();

    std::string hash_;
    farm::SceneBundle bundle_;
    std::mutex buildMutex_;
    bool built_ = false;
    std::unique_ptr<render::World> world_;  // set when the build succeeded
    std::string error_;                     // why the build failed otherwise
};

// The scene bundles kept across renders, by hash, least recently used evicted first. Used by
// the connection thread only.
class BundleCache {
public:
    // Keeps at most `capacity` bundles (at least one).
    explicit BundleCache(size_t capacity);

    // The bundle with this hash, now the most recently used; null when not cached.
    std::shared_ptr<CachedBundle> Find(const std::string& hash);
    // Adds `bundle` as the most recently used and evicts beyond the capacity. Jobs in flight
    // hold their bundle by shared_ptr, so evicting never pulls a World from under a render
    // thread.
    void Insert(std::shared_ptr<CachedBundle> bundle);

    size_t size() const { return bundles_.size(); }
    size_t capacity() const { return capacity_; }

private:
    size_t capacity_;
    std::list<std::shared_ptr<CachedBundle>> bundles_;  // most recently used first
};

}  // namespace rayfarm::worker
