#include "common/farm/bundle_file.h"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

#include "common/farm/convert.h"
#include "common/image/temporary_path.h"
#include "common/net/framing.h"
#include "proto/rayfarm.pb.h"

namespace rayfarm::farm {
namespace {

constexpr char kFirstLine[] = "rayfarm bundle 1\n";
constexpr size_t kFirstLineBytes = sizeof kFirstLine - 1;

namespace fs = std::filesystem;

}  // namespace

bool IsBundleFile(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == kBundleFileExtension;
}

Expected<SceneBundle> PortableBundle(const SceneBundle& bundle) {
    std::error_code error;
    const fs::path folder = fs::absolute(bundle.mainFile, error).lexically_normal().parent_path();
    if (error) return Status::Error(bundle.mainFile + ": " + error.message());
    // Names are made absolute against the current folder, the one the recorded relative
    // names are relative to; only fs::current_path can fail, and it did not just above.
    auto rename = [&](const std::string& name) {
        return fs::absolute(name).lexically_normal().lexically_relative(folder).string();
    };
    SceneBundle portable;
    portable.format = bundle.format;
    portable.mainFile = rename(bundle.mainFile);
    for (const auto& [name, bytes] : bundle.files) portable.files.emplace(rename(name), bytes);
    // Relative references resolve against the file that makes them, so they survive the
    // renaming; an absolute one does not. Parsing the renamed files finds every such case.
    scene::MemoryFileSource files(portable.files);
    Expected<FarmScene> parsed = ParseFarmScene(portable.mainFile, portable.format, files);
    if (!parsed.ok()) {
        return Status::Error(bundle.mainFile +
                             ": cannot make a bundle of it: " + parsed.status().message() +
                             " (in a bundle, every file is named relative to the scene file's "
                             "folder: a scene that names a file by an absolute path must name "
                             "it relative to itself)");
    }
    return portable;
}

Status WriteBundleFile(const SceneBundle& bundle, const std::string& path) {
    proto::Bundle message;
    ToProto(bundle, BundleHash(bundle), &message);
    const std::string temporary = image::TemporaryPathFor(path);
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        if (!out) return Status::Error(path + ": cannot write (cannot create a file there)");
        out.write(kFirstLine, std::streamsize(kFirstLineBytes));
        message.SerializeToOstream(&out);
        out.close();
        if (!out) {
            std::error_code ignored;
            fs::remove(temporary, ignored);
            return Status::Error(path + ": cannot write (the disk may be full)");
        }
    }
    std::error_code error;
    fs::rename(temporary, path, error);
    if (error) {
        std::error_code ignored;
        fs::remove(temporary, ignored);
        return Status::Error(path + ": cannot write: " + error.message());
    }
    return Status::Ok();
}

Expected<SceneBundle> ReadBundleFile(const std::string& path) {
    std::error_code error;
    const uintmax_t size = fs::file_size(path, error);
    if (error) return Status::Error(path + ": cannot read: " + error.message());
    // The bundle travels as one message: a file beyond the wire's limit could never be shipped,
    // and is not read into memory either.
    if (size > uintmax_t(net::kMaxMessageBytes) + kFirstLineBytes) {
        return Status::Error(path + ": " + std::to_string(size) +
                             " bytes, more than a scene bundle may hold (" +
                             std::to_string(net::kMaxMessageBytes) + ")");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status::Error(path + ": cannot open file");
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) return Status::Error(path + ": read error");
    if (bytes.compare(0, kFirstLineBytes, kFirstLine) != 0) {
        return Status::Error(path +
                             ": not a rayfarm scene bundle (it does not start with "
                             "'rayfarm bundle 1'; make one with rayfarm bundle SCENE -o FILE.rfb)");
    }
    proto::Bundle message;
    if (!message.ParseFromArray(bytes.data() + kFirstLineBytes,
                                int(bytes.size() - kFirstLineBytes))) {
        return Status::Error(path + ": the scene bundle is damaged (cut short or changed)");
    }
    Expected<SceneBundle> bundle = FromProto(message);
    if (!bundle.ok()) {
        return Status::Error(path + ": the scene bundle is damaged: " + bundle.status().message());
    }
    return bundle;
}

Expected<FarmScene> FarmSceneOf(SceneBundle bundle) {
    scene::MemoryFileSource files(bundle.files);
    Expected<FarmScene> parsed = ParseFarmScene(bundle.mainFile, bundle.format, files);
    if (!parsed.ok()) return parsed.status();
    parsed->bundle = std::move(bundle);
    return parsed;
}

}  // namespace rayfarm::farm
