#pragma once

#include <string>

#include "common/util/status.h"

namespace rayfarm::render {

// A window of the frame, in pixels: columns [x0, x1) and rows [y0, y1). X1 and Y1 are
// exclusive, as a TileRect's are, so the cropped image is (x1 - x0) x (y1 - y0) and
// 0,0,W,H is the whole frame. pbrt's `cropwindow` is the same idea in fractions of the frame;
// whole pixels name exactly the pixel a user is looking at.
struct CropWindow {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    bool operator==(const CropWindow&) const = default;
    // "X0,Y0,X1,Y1", as --crop takes it.
    std::string ToText() const;
};

// Ok when `crop` holds at least one pixel and lies inside a width x height frame; otherwise
// the error names the bound that fails and the frame's size.
Status CheckCropWindow(const CropWindow& crop, int width, int height);

}  // namespace rayfarm::render
