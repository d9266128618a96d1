#include "api/output_image.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace rayfarm::api {
namespace {

constexpr std::string_view kKnownExtensions[] = {".png", ".jpg", ".jpeg", ".tif", ".tiff",
                                                 ".exr", ".hdr", ".bmp",  ".ppm", ".tga"};

// A folder only this process writes in, removed with everything in it when it goes.
class PrivateFolder {
public:
    PrivateFolder() {
        std::string pattern = (std::filesystem::temp_directory_path() / "rayfarm-image-XXXXXX");
        if (::mkdtemp(pattern.data()) != nullptr) path_ = pattern;
    }
    ~PrivateFolder() {
        std::error_code ignored;
        if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
    }
    PrivateFolder(const PrivateFolder&) = delete;
    PrivateFolder& operator=(const PrivateFolder&) = delete;
    const std::string& path() const { return path_; }

private:
    std::string path_;
};

}  // namespace

image::WriteOptions RenderOutputOptions(const std::string& scene,
                                        const render::RenderSettings& settings,
                                        image::Transfer transfer) {
    image::WriteOptions write;
    write.transfer = transfer;
    write.metadata["rayfarm:scene"] = scene;
    write.metadata["rayfarm:settings"] = settings.Describe();
    write.metadata["Software"] =
        std::string("rayfarm ") + RAYFARM_VERSION + " (" + RAYFARM_GIT_REV + ")";
    return write;
}

bool IsKnownImageExtension(std::string_view extension) {
    for (std::string_view known : kKnownExtensions) {
        if (extension == known) return true;
    }
    return false;
}

std::string_view ImageContentType(std::string_view extension) {
    if (extension == ".png") return "image/png";
    if (extension == ".jpg" || extension == ".jpeg") return "image/jpeg";
    if (extension == ".tif" || extension == ".tiff") return "image/tiff";
    if (extension == ".exr") return "image/x-exr";
    if (extension == ".bmp") return "image/bmp";
    return "application/octet-stream";
}

Expected<std::string> EncodeImage(const image::Image& image, std::string_view extension,
                                  const image::WriteOptions& options) {
    if (!IsKnownImageExtension(extension)) {
        return Status::Error("unknown image format '" + std::string(extension) +
                             "' (use png, jpg, tif, exr, hdr, bmp, ppm or tga)");
    }
    PrivateFolder folder;
    if (folder.path().empty()) return Status::Error("cannot make a temporary folder");
    const std::string path = folder.path() + "/image" + std::string(extension);
    RAYFARM_RETURN_IF_ERROR(image::WriteImage(path, image, options));
    std::ifstream in(path, std::ios::binary);
    std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (in.bad()) return Status::Error(path + ": cannot read back the encoded image");
    return bytes;
}

}  // namespace rayfarm::api
