// Image files, through the OpenImageIO module that is loaded on the first call that needs it;
// PNG output alone is written with libpng (png_writer.h) and never loads the module.
// OpenImageIO 2.4 links ~260 shared libraries; resolving their ~157k symbols took 0.2 s of
// every process start (72% of `rayfarm --help`, measured with perf), paid even by a worker
// whose scene has no texture. The checks that need no image library stay here, so that bad
// input is refused without loading it.
#include "common/image/image.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include <cstdlib>
#include <exception>
#include <filesystem>
#include <glm/gtc/type_ptr.hpp>
#include <system_error>
#include <type_traits>

#include "common/image/image_module.h"
#include "common/image/png_writer.h"
#include "common/image/temporary_path.h"

namespace rayfarm::image {
namespace {

namespace fs = std::filesystem;

// The module reads into and writes from the pixel vector directly, as 3 floats per pixel.
static_assert(sizeof(Color) == 3 * sizeof(float) && std::is_standard_layout_v<Color>);

// Where a bare module name is looked for, said in the error so that a person knows where to
// put the file: the RUNPATH of our executables is $ORIGIN/../lib.
std::string ModuleSearchHint() {
    std::error_code ec;
    const fs::path executable = fs::read_symlink("/proc/self/exe", ec);
    const std::string lib = ec ? std::string("the lib folder beside the executable's bin folder")
                               : (executable.parent_path().parent_path() / "lib").string();
    return "the module belongs in " + lib + " and needs OpenImageIO 2.4 installed; " +
           kImageModuleVariable + " overrides its path";
}

// What the module's callbacks fill in. The callbacks are called from the module through the
// C interface, so nothing may be thrown out of them.
struct Collector {
    Image* image = nullptr;
    std::map<std::string, std::string>* metadata = nullptr;
    std::string error;
};

float* AllocatePixels(void* context, int width, int height) {
    Image& image = *static_cast<Collector*>(context)->image;
    try {
        if (width <= 0 || height <= 0) return nullptr;
        image.width = width;
        image.height = height;
        image.pixels.assign(size_t(width) * size_t(height), Color(0.0f));
        return glm::value_ptr(image.pixels.front());
    } catch (const std::exception&) {
        return nullptr;  // the module reports it as out of memory
    }
}

void AddAttribute(void* context, const char* key, const char* value) {
    Collector& collector = *static_cast<Collector*>(context);
    try {
        if (collector.metadata != nullptr) (*collector.metadata)[key] = value;
    } catch (const std::exception& e) {
        if (collector.error.empty()) collector.error = e.what();
    }
}

void SetError(void* context, const char* message) {
    Collector& collector = *static_cast<Collector*>(context);
    try {
        collector.error = message;
    } catch (const std::exception&) {
        collector.error.clear();  // the caller falls back to a message of its own
    }
}

RayfarmImageSink SinkFor(Collector& collector) {
    return RayfarmImageSink{&collector, AllocatePixels, AddAttribute, SetError};
}

// The module's table, or why there is none, as an error of an operation on `name`.
Expected<const RayfarmImageApi*> ModuleFor(const std::string& prefix) {
    const Expected<const RayfarmImageApi*>& module = ImageModule();
    if (!module) return Status::Error(prefix + module.status().message());
    return *module;
}

// The outcome of a module call: its message when it failed, else `collector`'s own error
// (a callback that could not store what it was given).
Status Outcome(int ok, const Collector& collector, const std::string& prefix) {
    if (ok != 0 && collector.error.empty()) return Status::Ok();
    if (!collector.error.empty()) {
        // The module's messages carry the prefix already; a callback's do not.
        if (ok == 0) return Status::Error(collector.error);
        return Status::Error(prefix + collector.error);
    }
    return Status::Error(prefix + "the image module failed without saying why");
}

Status WriteChecked(const std::string& path, const Image& image, const WriteOptions& options) {
    const std::string prefix = "cannot write image " + path + ": ";
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * size_t(image.height)) {
        return Status::Error(prefix + "the image is empty or its pixel count does not match " +
                             std::to_string(image.width) + "x" + std::to_string(image.height));
    }
    // Said plainly here; OpenImageIO would report it as failing to open the temporary file.
    const fs::path folder = fs::path(path).parent_path();
    std::error_code ec;
    if (!folder.empty() && !fs::is_directory(folder, ec)) {
        return Status::Error(prefix + "the folder " + folder.string() + " does not exist");
    }
    // The most common output needs no OpenImageIO: a render that writes a PNG never loads it.
    if (IsPngPath(path)) return WritePng(path, image, options);
    Expected<const RayfarmImageApi*> module = ModuleFor(prefix);
    if (!module) return module.status();

    std::vector<const char*> keys;
    std::vector<const char*> values;
    for (const auto& [key, value] : options.metadata) {
        keys.push_back(key.c_str());
        values.push_back(value.c_str());
    }
    const int transfer =
        options.transfer == Transfer::kLinear ? kRayfarmTransferLinear : kRayfarmTransferSrgb;
    Collector collector;
    const RayfarmImageSink sink = SinkFor(collector);
    const int ok = (*module)->write(path.c_str(), image.width, image.height,
                                    glm::value_ptr(image.pixels.front()), transfer, keys.data(),
                                    values.data(), keys.size(), &sink);
    return Outcome(ok, collector, prefix);
}

// Reads the file `name`, or the bytes of `bytes` when it is not null.
Expected<Image> ReadChecked(const std::string& name, const std::string* bytes) {
    const std::string prefix = "cannot read image " + name + ": ";
    Expected<const RayfarmImageApi*> module = ModuleFor(prefix);
    if (!module) return module.status();
    Image image;
    Collector collector;
    collector.image = &image;
    const RayfarmImageSink sink = SinkFor(collector);
    const int ok = bytes == nullptr
                       ? (*module)->read(name.c_str(), nullptr, 0, &sink)
                       : (*module)->read(name.c_str(), bytes->data(), bytes->size(), &sink);
    Status status = Outcome(ok, collector, prefix);
    if (!status.ok()) return status;
    return image;
}

}  // namespace

Expected<const RayfarmImageApi*> LoadImageModule(const std::string& path) {
    const bool bare = path.find('/') == std::string::npos;
    const std::string what = "cannot load the image module " + path + ": ";
    // dlerror() names the file already, most of the time; said once is enough.
    const auto failure = [&path, &what](const char* reason, const char* otherwise) {
        const std::string why = reason != nullptr ? reason : otherwise;
        return why.rfind(path + ": ", 0) == 0 ? Status::Error("cannot load the image module " + why)
                                              : Status::Error(what + why);
    };
    // RTLD_NOW: a module that lacks a symbol fails here, not in the middle of a render.
    // RTLD_LOCAL: OpenImageIO's hundreds of libraries stay out of the global symbol scope.
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
        Status status = failure(::dlerror(), "dlopen failed");
        if (!bare) return status;
        return Status::Error(status.message() + " (" + ModuleSearchHint() + ")");
    }
    // Never dlclose'd: OpenImageIO starts threads and registers exit handlers that must not
    // outlive its code.
    ::dlerror();  // clear, so that a null symbol is told apart from a failed lookup
    void* entry = ::dlsym(handle, RAYFARM_IMAGE_MODULE_ENTRY);
    if (entry == nullptr) {
        return failure(::dlerror(), "it has no " RAYFARM_IMAGE_MODULE_ENTRY);
    }
    // POSIX guarantees that a dlsym result converts to a function pointer (dlsym(3)).
    const auto function = reinterpret_cast<RayfarmImageModuleFunction>(entry);
    const RayfarmImageApi* api = function(RAYFARM_IMAGE_MODULE_ABI);
    if (api == nullptr || api->abi != RAYFARM_IMAGE_MODULE_ABI ||
        api->size < sizeof(RayfarmImageApi) || api->write == nullptr || api->read == nullptr ||
        api->read_metadata == nullptr) {
        return Status::Error(what + "it does not provide interface version " +
                             std::to_string(RAYFARM_IMAGE_MODULE_ABI) +
                             " (a module of another rayfarm build?)");
    }
    return api;
}

const Expected<const RayfarmImageApi*>& ImageModule() {
    // A function-local static is initialised once even when threads race to it (C++11
    // [stmt.dcl]/4), which is what makes the first image call of each thread safe.
    static const Expected<const RayfarmImageApi*> kModule = [] {
        const char* overridePath = std::getenv(kImageModuleVariable);
        return LoadImageModule(overridePath != nullptr && overridePath[0] != '\0'
                                   ? std::string(overridePath)
                                   : std::string(kImageModuleFile));
    }();
    return kModule;
}

Status CheckCanWrite(const std::string& path) {
    const std::string prefix = "cannot write image " + path + ": ";
    const fs::path folder = fs::path(path).parent_path();
    std::error_code ec;
    if (!folder.empty() && !fs::is_directory(folder, ec)) {
        return Status::Error(prefix + "the folder " + folder.string() + " does not exist");
    }
    // Creating the very file the writer would create is the only test that also holds for
    // root, read-only mounts and ACLs; access(W_OK) answers for none of them.
    const std::string probe = TemporaryPathFor(path);
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) {
        const std::string reason = std::generic_category().message(errno);
        return Status::Error(
            prefix + "cannot create a file in " +
            (folder.empty() ? std::string("the current folder") : folder.string()) + " (" + reason +
            ")");
    }
    ::close(fd);
    ::unlink(probe.c_str());
    if (IsPngPath(path)) return Status::Ok();
    Expected<const RayfarmImageApi*> module = ModuleFor(prefix);
    return module ? Status::Ok() : module.status();
}

// The standard library can throw here too (bad_alloc); the API promises a Status instead, so
// each entry point converts. The module converts its own exceptions.

Status WriteImage(const std::string& path, const Image& image, const WriteOptions& options) {
    try {
        return WriteChecked(path, image, options);
    } catch (const std::exception& e) {
        return Status::Error("cannot write image " + path + ": " + e.what());
    }
}

Expected<Image> ReadImage(const std::string& path) {
    try {
        return ReadChecked(path, nullptr);
    } catch (const std::exception& e) {
        return Status::Error("cannot read image " + path + ": " + e.what());
    }
}

Expected<Image> DecodeImage(const std::string& bytes, const std::string& name) {
    try {
        if (bytes.empty()) return Status::Error("cannot read image " + name + ": it is empty");
        return ReadChecked(name, &bytes);
    } catch (const std::exception& e) {
        return Status::Error("cannot read image " + name + ": " + e.what());
    }
}

Expected<std::map<std::string, std::string>> ReadMetadata(const std::string& path) {
    try {
        const std::string prefix = "cannot read image " + path + ": ";
        Expected<const RayfarmImageApi*> module = ModuleFor(prefix);
        if (!module) return module.status();
        std::map<std::string, std::string> metadata;
        Collector collector;
        collector.metadata = &metadata;
        const RayfarmImageSink sink = SinkFor(collector);
        Status status = Outcome((*module)->read_metadata(path.c_str(), &sink), collector, prefix);
        if (!status.ok()) return status;
        return metadata;
    } catch (const std::exception& e) {
        return Status::Error("cannot read image " + path + ": " + e.what());
    }
}

}  // namespace rayfarm::image
