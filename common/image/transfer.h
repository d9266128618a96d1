#pragma once

namespace rayfarm::image {

// How linear values become 8- or 16-bit integers in low-dynamic-range files.
enum class Transfer { kSrgb, kLinear };

}  // namespace rayfarm::image
