// The OpenImageIO side of common/image: reading and writing image files. Built as a module
// (librayfarm_image_oiio.so) that image.cpp loads on first use, so that processes which never
// touch an image file do not pay for loading OpenImageIO (see oiio_module.h). Everything in
// memory is linear float RGB; the encoding (bit depth, transfer curve) is decided here, at the
// file boundary, so that the renderer never sees an sRGB-encoded value.
#include "common/image/oiio/oiio_module.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "common/image/encode.h"
#include "common/image/oiio/description_metadata.h"
#include "common/image/srgb.h"
#include "common/image/temporary_path.h"
#include "common/image/transfer.h"
#include "common/util/status.h"

namespace rayfarm::image {
namespace {

namespace fs = std::filesystem;

// How samples are stored in the file we write or read.
enum class Storage { kUint8, kUint16, kFloat };

// A corrupt header can claim any size; refusing absurd ones turns a bad_alloc (or an
// overflowing size computation) into an ordinary error. 2^28 pixels is a 16k x 16k image.
constexpr size_t kMaxPixels = size_t(1) << 28;

std::string LowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

// OpenEXR and Radiance HDR exist to hold linear floats; TIFF gets 16 bits so that a written
// TIFF keeps more than a PNG would; every other format gets 8 bits, which all of them accept.
Storage WriteStorageFor(const std::string& formatName, const std::string& ext) {
    if (formatName == "openexr" || formatName == "hdr" || ext == ".pfm") return Storage::kFloat;
    if (formatName == "tiff") return Storage::kUint16;
    return Storage::kUint8;
}

void RemoveQuietly(const std::string& path) {
    std::error_code ignored;
    fs::remove(path, ignored);
}

// What WriteImage hands over: `rgb` holds width * height * 3 linear floats.
struct WriteRequest {
    std::string path;
    int width = 0;
    int height = 0;
    const float* rgb = nullptr;
    Transfer transfer = Transfer::kSrgb;
    const char* const* keys = nullptr;
    const char* const* values = nullptr;
    size_t count = 0;
};

// The samples in the file's storage: in buffers that live as long as the write, or the
// caller's floats where the file takes them as they are.
struct EncodedSamples {
    OIIO::TypeDesc type;
    std::vector<uint8_t> bytes8;
    std::vector<uint16_t> words16;
    std::vector<float> floats;
    const void* data = nullptr;
};

// `values` linear floats as integer code values, by `encode` (EncodeUint8 or EncodeUint16).
template <typename Sample, typename EncodeFunction>
const void* EncodeIntegers(const float* rgb, size_t values, Transfer transfer,
                           EncodeFunction encode, std::vector<Sample>& out) {
    out.resize(values);
    for (size_t i = 0; i < values; ++i) out[i] = encode(rgb[i], transfer);
    return out.data();
}

EncodedSamples Encode(const WriteRequest& request, Storage storage, bool openExr) {
    const size_t values = size_t(request.width) * size_t(request.height) * 3;
    const float* rgb = request.rgb;
    EncodedSamples out;
    switch (storage) {
        case Storage::kUint8:
            out.type = OIIO::TypeDesc::UINT8;
            out.data = EncodeIntegers(rgb, values, request.transfer, EncodeUint8, out.bytes8);
            break;
        case Storage::kUint16:
            out.type = OIIO::TypeDesc::UINT16;
            out.data = EncodeIntegers(rgb, values, request.transfer, EncodeUint16, out.words16);
            break;
        case Storage::kFloat:
            out.type = OIIO::TypeDesc::FLOAT;  // not HALF: round trips must be exact
            // OpenEXR stores NaN and infinity as they are, so it takes the caller's floats
            // without a copy (a frame's worth of memory at the end of a render); RGBE (and
            // PFM readers) cannot represent them or negatives, so those formats get the
            // nearest storable value.
            if (openExr) {
                out.data = rgb;
                break;
            }
            out.floats.assign(rgb, rgb + values);
            for (float& f : out.floats) {
                if (std::isnan(f) || f < 0) f = 0;
                f = std::min(f, std::numeric_limits<float>::max());
            }
            out.data = out.floats.data();
            break;
    }
    return out;
}

// Writes to a temporary file beside `path` and renames it into place, so that a failed or
// interrupted write never leaves a half image under the real name.
Status WriteAtomically(std::unique_ptr<OIIO::ImageOutput> out, const std::string& path,
                       const OIIO::ImageSpec& spec, const EncodedSamples& samples,
                       const std::string& prefix) {
    const std::string temporary = TemporaryPathFor(path);
    if (!out->open(temporary, spec)) {
        const std::string error = out->geterror();
        RemoveQuietly(temporary);
        return Status::Error(prefix + error);
    }
    const bool wrote = out->write_image(samples.type, samples.data);
    // close() flushes, so it can fail too (a full disk shows up here).
    const bool closed = out->close();
    if (!wrote || !closed) {
        const std::string error = out->geterror();
        out.reset();
        RemoveQuietly(temporary);
        return Status::Error(prefix + (error.empty() ? "the writer failed" : error));
    }
    out.reset();
    std::error_code ec;
    fs::rename(temporary, path, ec);
    if (ec) {
        RemoveQuietly(temporary);
        return Status::Error(prefix +
                             "cannot rename the temporary file into place: " + ec.message());
    }
    return Status::Ok();
}

// The TIFF and JPEG writers keep only the attributes they know; the others we write keep any
// (PNG as text chunks, EXR as header attributes) or no text at all (HDR; Targa's comment field
// holds 324 characters). OpenImageIO's "arbitrary_metadata" query says no for PNG too, which
// keeps them, so the list is ours.
bool KeepsAnyAttribute(const std::string& formatName) {
    return formatName != "tiff" && formatName != "jpeg";
}

// Every entry of the request as an attribute of `spec`. Writers that keep only the attributes
// they know would drop ours, so those travel packed in ImageDescription, unless the caller set
// a description of its own.
void AttachMetadata(const WriteRequest& request, bool keepsAnyAttribute, OIIO::ImageSpec& spec) {
    std::vector<std::pair<std::string, std::string>> packed;
    for (size_t i = 0; i < request.count; ++i) {
        std::string key = request.keys[i];
        std::string value = request.values[i];
        if (!keepsAnyAttribute && IsRayfarmKey(key)) {
            packed.emplace_back(std::move(key), std::move(value));
        } else {
            spec.attribute(key, value);
        }
    }
    if (!packed.empty() && spec.find_attribute("ImageDescription") == nullptr) {
        spec.attribute("ImageDescription", PackDescription(packed));
    }
}

// image.cpp has checked the pixel count and the folder; these checks only keep a wrong
// caller of the C interface from reading out of bounds.
Status WriteUnchecked(const WriteRequest& request) {
    const std::string& path = request.path;
    const std::string prefix = "cannot write image " + path + ": ";
    if (request.width <= 0 || request.height <= 0 || request.rgb == nullptr) {
        return Status::Error(prefix + "the image is empty");
    }
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
    if (!out) return Status::Error(prefix + OIIO::geterror());

    const Storage storage = WriteStorageFor(out->format_name(), LowerExtension(path));
    const EncodedSamples samples =
        Encode(request, storage, out->format_name() == std::string("openexr"));
    OIIO::ImageSpec spec(request.width, request.height, 3, samples.type);
    AttachMetadata(request, KeepsAnyAttribute(out->format_name()), spec);
    const bool linear = storage == Storage::kFloat || request.transfer == Transfer::kLinear;
    spec.attribute("oiio:ColorSpace", linear ? "linear" : "sRGB");
    return WriteAtomically(std::move(out), path, spec, samples, prefix);
}

// How integer code values of a file we read map to linear values.
enum class Curve { kLinear, kSrgb, kGamma };

bool NamesLinear(const std::string& colorSpace) {
    std::string lower = colorSpace;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return lower == "linear" || lower == "scene_linear" || lower == "lin_srgb" ||
           lower == "lin_rec709" || lower == "srgb_linear" || lower == "linear rec.709 (srgb)";
}

// A table from code value to linear value for integer samples of `levels` code values.
std::vector<float> DecodeTable(size_t levels, Curve curve, float gamma) {
    std::vector<float> table(levels);
    const double maxCode = double(levels - 1);
    for (size_t code = 0; code < levels; ++code) {
        const float unit = static_cast<float>(double(code) / maxCode);
        switch (curve) {
            case Curve::kLinear:
                table[code] = unit;
                break;
            case Curve::kSrgb:
                table[code] = SrgbToLinear(unit);
                break;
            case Curve::kGamma:
                table[code] = static_cast<float>(std::pow(double(unit), double(gamma)));
                break;
        }
    }
    return table;
}

// Takes the colour channels of an n-channel pixel into 3 floats of `rgb`: grey is replicated,
// grey+alpha keeps the grey, RGB(A...) keeps the first three.
template <typename Sample, typename ToLinear>
void Gather(const std::vector<Sample>& samples, int channels, ToLinear toLinear, size_t pixels,
            float* rgb) {
    for (size_t i = 0; i < pixels; ++i) {
        const Sample* p = samples.data() + i * size_t(channels);
        float* q = rgb + i * 3;
        if (channels < 3) {
            q[0] = q[1] = q[2] = toLinear(p[0]);
        } else {
            q[0] = toLinear(p[0]);
            q[1] = toLinear(p[1]);
            q[2] = toLinear(p[2]);
        }
    }
}

// The storage we decode a file's samples into: its own bit depth for integers, floats for
// anything wider.
Storage ReadStorageFor(const OIIO::ImageSpec& spec) {
    const auto base = OIIO::TypeDesc::BASETYPE(spec.format.basetype);
    if (base == OIIO::TypeDesc::UINT8 || base == OIIO::TypeDesc::INT8) return Storage::kUint8;
    if (base == OIIO::TypeDesc::HALF || base == OIIO::TypeDesc::FLOAT ||
        base == OIIO::TypeDesc::DOUBLE) {
        return Storage::kFloat;
    }
    return Storage::kUint16;
}

// Integer samples: a file tagged linear is taken as linear, a gamma-tagged one (PNG gAMA)
// by its exponent, one tagged sRGB by the sRGB curve. Untagged data is sRGB when it is
// 8-bit or PNG/JPEG (what such files hold by convention; the PNG and JPEG writers of
// OpenImageIO tag sRGB themselves), linear otherwise: a TIFF has no tag that says
// "linear", so our linear 16-bit TIFFs come back untagged while sRGB ones carry
// Exif:ColorSpace = 1, which the reader reports as sRGB.
Curve ReadCurveFor(const OIIO::ImageSpec& spec, const std::string& format, Storage storage,
                   float gamma) {
    const std::string colorSpace = spec.get_string_attribute("oiio:ColorSpace");
    if (NamesLinear(colorSpace)) return Curve::kLinear;
    if (colorSpace.rfind("Gamma", 0) == 0 && gamma > 0 && std::isfinite(gamma)) {
        return gamma == 1.0f ? Curve::kLinear : Curve::kGamma;
    }
    if (colorSpace.empty() && storage == Storage::kUint16 && format != "png" && format != "jpeg") {
        return Curve::kLinear;
    }
    return Curve::kSrgb;
}

// Reads the samples as `storage` and gathers them into `rgb` as linear floats.
bool ReadPixels(OIIO::ImageInput& in, Storage storage, Curve curve, float gamma, float* rgb) {
    const OIIO::ImageSpec& spec = in.spec();
    const int channels = spec.nchannels;
    const size_t pixels = size_t(spec.width) * size_t(spec.height);
    const size_t values = pixels * size_t(channels);
    bool ok = false;
    if (storage == Storage::kUint8) {
        std::vector<uint8_t> samples(values);
        ok = in.read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, samples.data());
        const std::vector<float> table = DecodeTable(256, curve, gamma);
        const auto toLinear = [&table](uint8_t s) { return table[s]; };
        Gather(samples, channels, toLinear, pixels, rgb);
    } else if (storage == Storage::kUint16) {
        std::vector<uint16_t> samples(values);
        ok = in.read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT16, samples.data());
        const std::vector<float> table = DecodeTable(65536, curve, gamma);
        const auto toLinear = [&table](uint16_t s) { return table[s]; };
        Gather(samples, channels, toLinear, pixels, rgb);
    } else {
        std::vector<float> samples(values);
        ok = in.read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, samples.data());
        const auto asIs = [](float s) { return s; };
        Gather(samples, channels, asIs, pixels, rgb);
    }
    return ok;
}

Status ReadUnchecked(const std::string& name, OIIO::Filesystem::IOProxy* proxy,
                     const RayfarmImageSink& sink) {
    const std::string prefix = "cannot read image " + name + ": ";
    OIIO::ImageSpec config;
    // Colour as stored: PNG readers otherwise premultiply by alpha, which would darken the
    // colour we keep once alpha is dropped.
    config.attribute("oiio:UnassociatedAlpha", 1);
    // OpenImageIO 2.4 ignores the ioproxy argument of open() for the plugins we use and
    // looks for a file called `name`; the proxy handed over in the configuration is honoured.
    if (proxy != nullptr) config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(name, &config);
    if (!in) {
        std::string error = OIIO::geterror();
        return Status::Error(prefix + (error.empty() ? "not a readable image" : error));
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
        return Status::Error(prefix + "the file declares no pixels");
    }
    const size_t pixels = size_t(spec.width) * size_t(spec.height);
    if (pixels > kMaxPixels || spec.depth > 1) {
        return Status::Error(prefix + "the image is too large (" + std::to_string(spec.width) +
                             "x" + std::to_string(spec.height) + ")");
    }

    const Storage storage = ReadStorageFor(spec);
    const float gamma = spec.get_float_attribute("oiio:Gamma", 0.0f);
    const Curve curve = ReadCurveFor(spec, in->format_name(), storage, gamma);
    float* rgb = sink.allocate(sink.context, spec.width, spec.height);
    if (rgb == nullptr) {
        return Status::Error(prefix + "out of memory for " + std::to_string(spec.width) + "x" +
                             std::to_string(spec.height) + " pixels");
    }
    if (!ReadPixels(*in, storage, curve, gamma, rgb)) {
        const std::string error = in->geterror();
        return Status::Error(prefix + (error.empty() ? "the pixels cannot be decoded" : error));
    }
    in->close();
    return Status::Ok();
}

Status ReadMetadataUnchecked(const std::string& path, const RayfarmImageSink& sink) {
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
    if (!in) return Status::Error("cannot read image " + path + ": " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    for (const OIIO::ParamValue& p : spec.extra_attribs) {
        if (p.type() == OIIO::TypeDesc::STRING) {
            sink.attribute(sink.context, p.name().c_str(), p.get_string().c_str());
        }
    }
    // What AttachMetadata packed, under the keys it was written with. An attribute the file
    // holds under the same name was reported above and wins.
    const std::string description = spec.get_string_attribute("ImageDescription");
    for (const auto& [key, value] : UnpackDescription(description)) {
        if (spec.find_attribute(key) == nullptr) {
            sink.attribute(sink.context, key.c_str(), value.c_str());
        }
    }
    in->close();
    return Status::Ok();
}

// Hands a failure to the caller; 0 is the C interface's "failed".
int Report(const Status& status, const RayfarmImageSink& sink) {
    if (status.ok()) return 1;
    sink.error(sink.context, status.message().c_str());
    return 0;
}

// "<action> <name>: <what>"; when even that message cannot be allocated, `what` alone.
int ReportException(const char* action, const char* name, const char* what,
                    const RayfarmImageSink& sink) noexcept {
    try {
        sink.error(sink.context, (std::string(action) + " " + name + ": " + what).c_str());
    } catch (...) {
        sink.error(sink.context, what);
    }
    return 0;
}

// The OpenImageIO plugins and the standard library can throw (bad_alloc, filesystem
// errors); nothing may unwind through the C interface, so each entry point converts.
template <typename Body>
int Guarded(const char* action, const char* name, const RayfarmImageSink& sink,
            Body body) noexcept {
    try {
        return Report(body(), sink);
    } catch (const std::exception& e) {
        return ReportException(action, name, e.what(), sink);
    } catch (...) {
        return ReportException(action, name, "unknown exception", sink);
    }
}

}  // namespace
}  // namespace rayfarm::image

extern "C" {

static int RayfarmImageWrite(const char* path, int width, int height, const float* rgb,
                             int transfer, const char* const* keys, const char* const* values,
                             size_t count, const RayfarmImageSink* sink) {
    using namespace rayfarm::image;  // NOLINT(google-build-using-namespace): C entry points
    return Guarded("cannot write image", path, *sink, [&] {
        WriteRequest request;
        request.path = path;
        request.width = width;
        request.height = height;
        request.rgb = rgb;
        request.transfer = transfer == kRayfarmTransferLinear ? Transfer::kLinear : Transfer::kSrgb;
        request.keys = keys;
        request.values = values;
        request.count = count;
        return WriteUnchecked(request);
    });
}

static int RayfarmImageRead(const char* name, const char* bytes, size_t size,
                            const RayfarmImageSink* sink) {
    using namespace rayfarm::image;  // NOLINT(google-build-using-namespace): C entry points
    return Guarded("cannot read image", name, *sink, [&] {
        if (bytes == nullptr) return ReadUnchecked(name, nullptr, *sink);
        OIIO::Filesystem::IOMemReader memory(bytes, size);
        return ReadUnchecked(name, &memory, *sink);
    });
}

static int RayfarmImageReadMetadata(const char* path, const RayfarmImageSink* sink) {
    using namespace rayfarm::image;  // NOLINT(google-build-using-namespace): C entry points
    return Guarded("cannot read image", path, *sink,
                   [&] { return ReadMetadataUnchecked(path, *sink); });
}

// The only symbol with default visibility (the module is built with -fvisibility=hidden).
__attribute__((visibility("default"))) const RayfarmImageApi* RayfarmImageModule(uint32_t abi) {
    static const RayfarmImageApi kApi = {
        RAYFARM_IMAGE_MODULE_ABI, sizeof(RayfarmImageApi),  RayfarmImageWrite,
        RayfarmImageRead,         RayfarmImageReadMetadata,
    };
    return abi == RAYFARM_IMAGE_MODULE_ABI ? &kApi : nullptr;
}

}  // extern "C"
