#pragma once

// Linear float -> integer code value, the one definition shared by the PNG writer
// (png_writer.cpp) and the OpenImageIO module (oiio/oiio_module.cpp): a PNG must get the same
// bytes whichever of them writes it.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "common/image/srgb.h"
#include "common/image/transfer.h"

namespace rayfarm::image {

// Clamps to [0, 1] (NaN becomes 0) and applies the transfer curve.
inline float EncodeUnit(float linear, Transfer transfer) {
    const float v = std::isnan(linear) ? 0.0f : std::clamp(linear, 0.0f, 1.0f);
    return transfer == Transfer::kSrgb ? LinearToSrgb(v) : v;
}

// Adding 0.5 then truncating rounds to nearest: the encoded value is >= 0. (lround would
// round the float sum differently in rare cases and so change images' bytes: hence the two
// NOLINTs of bugprone-incorrect-roundings.)
inline uint8_t EncodeUint8(float linear, Transfer transfer) {
    // NOLINTNEXTLINE(bugprone-incorrect-roundings): deliberate, see above
    return static_cast<uint8_t>(EncodeUnit(linear, transfer) * 255.0f + 0.5f);
}

inline uint16_t EncodeUint16(float linear, Transfer transfer) {
    // NOLINTNEXTLINE(bugprone-incorrect-roundings): deliberate, see above
    return static_cast<uint16_t>(EncodeUnit(linear, transfer) * 65535.0f + 0.5f);
}

}  // namespace rayfarm::image
