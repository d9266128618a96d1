#include "coordinator/parsed_bundles.h"

#include <algorithm>
#include <vector>

namespace rayfarm::coordinator {
namespace {

// Each field with its length before it: no name, however odd its bytes, can pass for another
// split of the same text.
void AppendField(std::string& key, const std::string& field) {
    key += std::to_string(field.size());
    key += ':';
    key += field;
}

}  // namespace

std::string ParsedBundles::KeyOf(const service::BundleManifest& manifest) {
    std::vector<const service::BundleFile*> files;
    for (const service::BundleFile& file : manifest.files) files.push_back(&file);
    std::sort(files.begin(), files.end(),
              [](const auto* a, const auto* b) { return a->name < b->name; });
    std::string key;
    AppendField(key, manifest.format);
    AppendField(key, manifest.mainFile);
    for (const service::BundleFile* file : files) {
        AppendField(key, file->name);
        AppendField(key, file->hash);
    }
    return key;
}

std::optional<size_t> ParsedBundles::LightsOf(const std::string& key) const {
    auto it = lights_.find(key);
    if (it == lights_.end()) return std::nullopt;
    return it->second;
}

void ParsedBundles::Remember(const std::string& key, size_t lights) {
    if (!lights_.emplace(key, lights).second) return;
    order_.push_back(key);
    while (order_.size() > kKept) {
        lights_.erase(order_.front());
        order_.pop_front();
    }
}

}  // namespace rayfarm::coordinator
