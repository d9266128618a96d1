#include "worker/bundle_cache.h"

#include <algorithm>

#include "common/scene/file_source.h"
#include "common/scene/load_world.h"
#include "common/util/stopwatch.h"

namespace rayfarm::worker {

std::optional<double> CachedBundle::BuildWorldOnce() {
    std::lock_guard lock(buildMutex_);
    if (built_) return std::nullopt;
    util::Stopwatch clock;
    BuildWorld();
    built_ = true;
    return clock.Seconds();
}

void CachedBundle::BuildWorld() {
    scene::MemoryFileSource files(bundle_.files);
    Expected<scene::LoadedWorld> loaded = scene::LoadWorld(bundle_.mainFile, bundle_.format, files);
    if (!loaded.ok()) {
        error_ = loaded.status().message();
        return;
    }
    world_ = std::make_unique<render::World>(std::move(loaded->world));
}

BundleCache::BundleCache(size_t capacity) : capacity_(std::max<size_t>(1, capacity)) {}

std::shared_ptr<CachedBundle> BundleCache::Find(const std::string& hash) {
    auto it = std::find_if(bundles_.begin(), bundles_.end(),
                           [&](const auto& bundle) { return bundle->hash() == hash; });
    if (it == bundles_.end()) return nullptr;
    bundles_.splice(bundles_.begin(), bundles_, it);
    return bundles_.front();
}

void BundleCache::Insert(std::shared_ptr<CachedBundle> bundle) {
    bundles_.push_front(std::move(bundle));
    while (bundles_.size() > capacity_) bundles_.pop_back();
}

}  // namespace rayfarm::worker
