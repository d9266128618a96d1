#include "common/render/crop_window.h"

namespace rayfarm::render {

std::string CropWindow::ToText() const {
    return std::to_string(x0) + "," + std::to_string(y0) + "," + std::to_string(x1) + "," +
           std::to_string(y1);
}

Status CheckCropWindow(const CropWindow& crop, int width, int height) {
    const std::string frame = std::to_string(width) + "x" + std::to_string(height);
    const std::string what = "crop " + crop.ToText() + " of the " + frame + " frame: ";
    if (crop.x0 < 0 || crop.y0 < 0) return Status::Error(what + "X0 and Y0 must be 0 or more");
    if (crop.x1 <= crop.x0 || crop.y1 <= crop.y0) {
        return Status::Error(what + "is empty (X1 must exceed X0 and Y1 exceed Y0; X1 and Y1 " +
                             "are exclusive)");
    }
    if (crop.x1 > width || crop.y1 > height) {
        return Status::Error(what + "reaches outside it (X1 and Y1 are exclusive: at most " +
                             std::to_string(width) + " and " + std::to_string(height) + ")");
    }
    return Status::Ok();
}

}  // namespace rayfarm::render
