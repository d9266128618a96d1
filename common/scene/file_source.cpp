#include "common/scene/file_source.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace rayfarm::scene {

std::string FileSource::Resolve(const std::string& from, const std::string& path) const {
    std::filesystem::path p(path);
    if (p.is_absolute() || from.empty()) return p.lexically_normal().string();
    return (std::filesystem::path(from).parent_path() / p).lexically_normal().string();
}

Expected<std::string> DiskFileSource::Read(const std::string& resolved) {
    std::ifstream in(resolved, std::ios::binary);
    if (!in) return Status::Error(resolved + ": cannot open file");
    std::ostringstream content;
    content << in.rdbuf();
    if (in.bad()) return Status::Error(resolved + ": read error");
    if (std::find(filesRead_.begin(), filesRead_.end(), resolved) == filesRead_.end()) {
        filesRead_.push_back(resolved);
    }
    return content.str();
}

Expected<std::string> RecordingFileSource::Read(const std::string& resolved) {
    auto it = recorded_.find(resolved);
    if (it != recorded_.end()) return it->second;
    Expected<std::string> bytes = DiskFileSource::Read(resolved);
    if (bytes.ok()) recorded_.emplace(resolved, *bytes);
    return bytes;
}

Expected<std::string> MemoryFileSource::Read(const std::string& resolved) {
    auto it = files_.find(resolved);
    if (it == files_.end()) return Status::Error(resolved + ": not in the scene bundle");
    return it->second;
}

}  // namespace rayfarm::scene
