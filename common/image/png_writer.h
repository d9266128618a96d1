#pragma once

// PNG output with libpng, so that writing the most common output format does not load
// OpenImageIO (whose ~260 libraries cost 0.2 s of CPU to load; see oiio/oiio_module.h).
// Reading PNG still goes through the module, which decodes these files exactly as it decodes
// the ones it writes itself: same code values, same colour tags, same text chunks.

#include <string>

#include "common/image/image.h"
#include "common/util/status.h"

namespace rayfarm::image {

// True when `path` ends in .png, in any case: WriteImage hands those to WritePng.
bool IsPngPath(const std::string& path);

// Writes `image` (non-empty, pixel count matching its size: WriteImage checks) as an 8-bit RGB
// PNG: each channel through EncodeUint8 (encode.h), tagged sRGB (sRGB, gAMA and cHRM chunks)
// or linear (gAMA 1.0) by options.transfer, each metadata entry as a text chunk (tEXt when
// the value is ASCII, else iTXt, the value taken as UTF-8). Keys must be PNG keywords: 1 to
// 79 printable ASCII characters without leading, trailing or consecutive spaces. The same
// image and options always give the same file bytes. Writes a temporary file beside `path`
// and renames it into place, so a failure leaves nothing behind; errors name `path`.
Status WritePng(const std::string& path, const Image& image, const WriteOptions& options);

}  // namespace rayfarm::image
