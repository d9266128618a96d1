#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/util/status.h"

namespace rayfarm::scene {

// Where a scene's files come from: the local filesystem for `rayfarm render`, a shipped
// bundle of bytes on a farm worker. Every read a parser or builder makes goes through here,
// so the coordinator can record exactly which assets a scene needs.
class FileSource {
public:
    virtual ~FileSource() = default;

    // Resolves `path` as written in the file `from` (relative paths are relative to the
    // folder of `from`; `from` empty means the working folder) to the name Read accepts.
    virtual std::string Resolve(const std::string& from, const std::string& path) const;

    // The whole content of a resolved file, or an error naming it.
    virtual Expected<std::string> Read(const std::string& resolved) = 0;
};

// Reads the local filesystem and remembers every file read, in order, for bundling.
class DiskFileSource : public FileSource {
public:
    Expected<std::string> Read(const std::string& resolved) override;
    const std::vector<std::string>& filesRead() const { return filesRead_; }

private:
    std::vector<std::string> filesRead_;
};

// Reads the local filesystem like DiskFileSource, but each file from disk once: it keeps the
// bytes it served and answers a second read of a file from them (the parser checks a texture
// that the world's builder reads again). What it recorded is exactly what was read, not a
// second read of files that might have changed meanwhile, which makes it a farm's bundle.
class RecordingFileSource : public DiskFileSource {
public:
    Expected<std::string> Read(const std::string& resolved) override;
    // Every file read, by resolved name.
    const std::map<std::string, std::string>& recorded() const { return recorded_; }
    // Hands the recording over (a bundle's files), leaving this source empty.
    std::map<std::string, std::string> TakeRecorded() { return std::move(recorded_); }

private:
    std::map<std::string, std::string> recorded_;
};

// Serves files from memory, keyed by resolved name (a farm worker's scene bundle).
class MemoryFileSource : public FileSource {
public:
    explicit MemoryFileSource(std::map<std::string, std::string> files)
        : files_(std::move(files)) {}
    Expected<std::string> Read(const std::string& resolved) override;

private:
    std::map<std::string, std::string> files_;
};

}  // namespace rayfarm::scene
