#include "common/scene/polygon_triangulation.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace rayfarm::scene {
namespace {

// Tolerances relative to the polygon's extent, so a millimetre-sized mountain facet and a
// kilometre-sized floor are judged alike. Far below any feature SPD writes (its smallest
// relative features are around 1e-4) and far above double rounding (1e-16).
constexpr double kRelativeLength = 1e-12;
constexpr double kRelativeArea = 1e-12;

// Twice the signed area of the 2D triangle (a, b, c): positive when counter-clockwise.
double Cross(const Vec2d& a, const Vec2d& b, const Vec2d& c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Whether p lies in the closed counter-clockwise triangle (a, b, c).
bool InTriangle(const Vec2d& a, const Vec2d& b, const Vec2d& c, const Vec2d& p) {
    return Cross(a, b, p) >= 0 && Cross(b, c, p) >= 0 && Cross(c, a, p) >= 0;
}

// A unit vector perpendicular to unit `w` (Duff et al., JCGT 2017, as in geometry/frame.h).
Vec3d Perpendicular(const Vec3d& w) {
    double sign = std::copysign(1.0, w.z);
    double a = -1.0 / (sign + w.z);
    double b = w.x * w.y * a;
    return Vec3d(1.0 + sign * w.x * w.x * a, sign * b, -sign * w.x);
}

// The polygon in its own plane, with axes (u, v) such that u x v is the Newell normal:
// counter-clockwise in 2D whatever its orientation in space.
std::vector<Vec2d> ProjectIntoPlane(std::span<const Vec3d> polygon, const Vec3d& unitNormal) {
    const Vec3d u = Perpendicular(unitNormal);
    const Vec3d v = glm::cross(unitNormal, u);
    std::vector<Vec2d> points(polygon.size());
    for (size_t i = 0; i < polygon.size(); ++i) {
        const Vec3d d = polygon[i] - polygon[0];
        points[i] = Vec2d(glm::dot(d, u), glm::dot(d, v));
    }
    return points;
}

// Ear clipping over a circular, doubly linked list of the vertices still to clip.
class EarClipper {
public:
    EarClipper(std::vector<Vec2d> points, double scale, std::vector<uint32_t>& triangles)
        : points_(std::move(points)),
          duplicateDistance2_((kRelativeLength * scale) * (kRelativeLength * scale)),
          areaTolerance_(kRelativeArea * scale * scale),
          triangles_(triangles) {}

    // Returns how many triangles it appended.
    int Run() {
        if (!BuildRing()) return 0;
        while (remaining_ > 3) {
            if (ClipAtOrAfterCursor()) continue;
            if (!ClipMostConvexCorner()) return added_;
        }
        if (Corner(cursor_) > areaTolerance_) Emit(cursor_);
        return added_;
    }

private:
    bool Same(size_t a, size_t b) const {
        const Vec2d d = points_[a] - points_[b];
        return glm::dot(d, d) <= duplicateDistance2_;
    }

    // The ring without consecutive repeats; false when fewer than three vertices remain.
    bool BuildRing() {
        ring_.reserve(points_.size());
        for (size_t i = 0; i < points_.size(); ++i) {
            if (ring_.empty() || !Same(ring_.back(), i)) ring_.push_back(uint32_t(i));
        }
        while (ring_.size() > 1 && Same(ring_.back(), ring_.front())) ring_.pop_back();
        remaining_ = ring_.size();
        if (remaining_ < 3) return false;
        prev_.resize(remaining_);
        next_.resize(remaining_);
        for (size_t k = 0; k < remaining_; ++k) {
            prev_[k] = uint32_t((k + remaining_ - 1) % remaining_);
            next_[k] = uint32_t((k + 1) % remaining_);
        }
        return true;
    }

    double Corner(uint32_t k) const {
        return Cross(points_[ring_[prev_[k]]], points_[ring_[k]], points_[ring_[next_[k]]]);
    }

    // An ear is a convex corner whose triangle holds no other remaining vertex (a vertex
    // at the same place as a corner, as where a polygon touches itself, does not count).
    bool IsEar(uint32_t k) const {
        const Vec2d& a = points_[ring_[prev_[k]]];
        const Vec2d& b = points_[ring_[k]];
        const Vec2d& c = points_[ring_[next_[k]]];
        for (uint32_t j = next_[next_[k]]; j != prev_[k]; j = next_[j]) {
            const uint32_t pj = ring_[j];
            if (Same(pj, ring_[prev_[k]]) || Same(pj, ring_[k]) || Same(pj, ring_[next_[k]])) {
                continue;
            }
            if (InTriangle(a, b, c, points_[pj])) return false;
        }
        return true;
    }

    void Emit(uint32_t k) {
        triangles_.insert(triangles_.end(), {ring_[prev_[k]], ring_[k], ring_[next_[k]]});
        ++added_;
    }

    void Unlink(uint32_t k) {
        cursor_ = prev_[k];
        next_[prev_[k]] = next_[k];
        prev_[next_[k]] = prev_[k];
        --remaining_;
    }

    // Walks the ring once from the cursor and removes the first vertex that is collinear
    // (a zero-width spike or a straight run: dropping it loses no area and would otherwise
    // become a sliver) or the tip of an ear.
    bool ClipAtOrAfterCursor() {
        uint32_t k = cursor_;
        for (size_t step = 0; step < remaining_; ++step, k = next_[k]) {
            const double area = Corner(k);
            if (std::abs(area) <= areaTolerance_) {
                Unlink(k);
                return true;
            }
            if (area > 0 && IsEar(k)) {
                Emit(k);
                Unlink(k);
                return true;
            }
        }
        return false;
    }

    // No ear: only possible for a polygon that is not simple (or is at the limit of double
    // precision). Clipping the most convex corner keeps the loop finite; false when no corner
    // has area left.
    bool ClipMostConvexCorner() {
        uint32_t best = cursor_;
        double bestArea = -1;
        uint32_t k = cursor_;
        for (size_t step = 0; step < remaining_; ++step, k = next_[k]) {
            if (Corner(k) > bestArea) {
                bestArea = Corner(k);
                best = k;
            }
        }
        if (!(bestArea > areaTolerance_)) return false;
        Emit(best);
        Unlink(best);
        return true;
    }

    const std::vector<Vec2d> points_;
    const double duplicateDistance2_;
    const double areaTolerance_;
    std::vector<uint32_t>& triangles_;
    std::vector<uint32_t> ring_;         // indices into points_ of the distinct vertices
    std::vector<uint32_t> prev_, next_;  // the ring's links, by position in ring_
    size_t remaining_ = 0;
    uint32_t cursor_ = 0;
    int added_ = 0;
};

}  // namespace

Vec3d PolygonNormal(std::span<const Vec3d> polygon) {
    // Relative to the first vertex: the same sum mathematically, less cancellation far from
    // the origin.
    Vec3d normal(0.0);
    if (polygon.empty()) return normal;
    const Vec3d origin = polygon[0];
    for (size_t i = 0; i < polygon.size(); ++i) {
        Vec3d a = polygon[i] - origin;
        Vec3d b = polygon[(i + 1) % polygon.size()] - origin;
        normal.x += (a.y - b.y) * (a.z + b.z);
        normal.y += (a.z - b.z) * (a.x + b.x);
        normal.z += (a.x - b.x) * (a.y + b.y);
    }
    return normal;
}

int TriangulatePolygon(std::span<const Vec3d> polygon, std::vector<uint32_t>& triangles) {
    const size_t count = polygon.size();
    if (count < 3) return 0;

    Vec3d lo = polygon[0], hi = polygon[0];
    for (const Vec3d& p : polygon) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    const Vec3d extent = hi - lo;
    const double scale = std::max({extent.x, extent.y, extent.z});
    if (!(scale > 0) || !std::isfinite(scale)) return 0;
    const double areaTolerance = kRelativeArea * scale * scale;

    const Vec3d normal = PolygonNormal(polygon);
    const double normalLength = glm::length(normal);
    if (!(normalLength > areaTolerance)) return 0;

    if (count == 3) {  // SPD's common case: no projection, no allocation
        triangles.insert(triangles.end(), {0u, 1u, 2u});
        return 1;
    }
    return EarClipper(ProjectIntoPlane(polygon, normal / normalLength), scale, triangles).Run();
}

}  // namespace rayfarm::scene
