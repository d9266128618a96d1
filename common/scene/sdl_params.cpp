#include "common/scene/sdl_params.h"

#include <cmath>
#include <sstream>

namespace rayfarm::scene::sdl {

std::string LocText(const FileLoc& loc) {
    return loc.file + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.column);
}

std::string NumberText(double value) {
    std::ostringstream out;
    out << value;
    return out.str();
}

Status CheckRange(const ParamValue& v, const std::string& what, double low, bool lowOpen,
                  double high, bool highOpen) {
    for (size_t i = 0; i < v.values.size(); ++i) {
        const double x = v.number(i);
        const bool belowLow = lowOpen ? x <= low : x < low;
        const bool aboveHigh = highOpen ? x >= high : x > high;
        if (belowLow || aboveHigh) {
            std::string range;
            if (std::isinf(high)) {
                range = (lowOpen ? "> " : ">= ") + NumberText(low);
            } else {
                range = std::string("in ") + (lowOpen ? "(" : "[") + NumberText(low) + ", " +
                        NumberText(high) + (highOpen ? ")" : "]");
            }
            return ErrorAt(v.loc(i), what + " must be " + range + ", got " + v.values[i].text);
        }
    }
    return Status::Ok();
}

Status CheckAtLeast(const ParamValue* v, const std::string& what, double low) {
    if (v == nullptr) return Status::Ok();
    return CheckRange(*v, what, low, false, INFINITY, true);
}

Status CheckAbove(const ParamValue* v, const std::string& what, double low) {
    if (v == nullptr) return Status::Ok();
    return CheckRange(*v, what, low, true, INFINITY, true);
}

Status CheckNonZeroVector(const ParamValue& v, const std::string& what, Vec3d& out) {
    out = v.vec3();
    if (glm::length(out) == 0) return ErrorAt(v.loc(), what + " must not be zero-length");
    return Status::Ok();
}

}  // namespace rayfarm::scene::sdl
