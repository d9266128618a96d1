#pragma once

#include <cstddef>
#include <string>

#include "common/image/image.h"

namespace rayfarm::image {

// Differences between two images of the same size, over RGB channels of linear values.
struct Comparison {
    double rmse = 0;  // root mean square difference over all channels
    double psnr = 0;  // 20 log10(1 / rmse) in dB, +infinity when identical
    double maxAbsDifference = 0;
    size_t differingPixels = 0;  // pixels with any channel that differs at all
    size_t pixels = 0;
};

// Errors when the sizes differ ("images differ in size: 640x480 vs 320x240"). A NaN on
// either side counts as a differing pixel.
Expected<Comparison> Compare(const Image& a, const Image& b);

// Reads both files (see ReadImage) and compares them. Errors name the file that cannot be
// read, or both files when their sizes differ.
Expected<Comparison> CompareFiles(const std::string& a, const std::string& b);

}  // namespace rayfarm::image
