#pragma once

#include <map>
#include <string>
#include <vector>

#include "common/geometry/vec.h"
#include "common/image/transfer.h"
#include "common/util/huge_page_allocator.h"
#include "common/util/status.h"

namespace rayfarm::image {

// A linear float RGB image, row-major, top row first.
struct Image {
    int width = 0;
    int height = 0;
    util::LargeVector<Color> pixels;  // a frame is megabytes: on huge pages (huge_page_allocator.h)

    Color& at(int x, int y) { return pixels[size_t(y) * width + x]; }
    const Color& at(int x, int y) const { return pixels[size_t(y) * width + x]; }
};

struct WriteOptions {
    Transfer transfer = Transfer::kSrgb;          // ignored for float formats (.exr, .hdr)
    std::map<std::string, std::string> metadata;  // stored as string attributes
};

// Writes `image` in the format named by the extension of `path` (.png .jpg .tif .exr .hdr …).
// Float formats keep linear floats; integer formats clamp to [0, 1] then apply the transfer.
// Errors name the file; a partially written file is removed. PNG is written here with libpng
// (png_writer.h), every other format through the OpenImageIO module.
Status WriteImage(const std::string& path, const Image& image, const WriteOptions& options);

// Whether WriteImage(path, …) can succeed, as far as can be known without the pixels: the folder
// exists and this process can create a file in it, and the format can be encoded (PNG always;
// any other format needs the OpenImageIO module to load). Meant for before a long render, so
// that a typo or a read-only folder costs nothing. Creates and removes one hidden file beside
// `path`. Errors name `path` as given, never the probe file.
Status CheckCanWrite(const std::string& path);

// Reads any format OpenImageIO knows into linear float RGB (grey is replicated, alpha
// dropped; 8-bit files tagged or assumed sRGB are linearised).
Expected<Image> ReadImage(const std::string& path);
// The same from file bytes held in memory; `name` (with extension) is used for messages
// and to pick the format.
Expected<Image> DecodeImage(const std::string& bytes, const std::string& name);

// The string attributes of a file (PNG text chunks, EXR headers, TIFF tags…), keyed by their
// OpenImageIO names: what WriteOptions::metadata stored comes back under the same keys, next
// to the format's own entries. Errors name the file.
Expected<std::map<std::string, std::string>> ReadMetadata(const std::string& path);

}  // namespace rayfarm::image
