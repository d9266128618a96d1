#pragma once

#include <cstdint>
#include <vector>

#include "common/geometry/ray.h"
#include "common/geometry/vec.h"
#include "common/render/geometry.h"
#include "common/render/world.h"

namespace rayfarm::render {

enum class RayKind {
    kCamera,
    kReflection,    // an exact mirror ray
    kGloss,         // a reflection ray perturbed by the material's gloss
    kRefraction,    // an exact refracted ray
    kTranslucency,  // a refracted ray perturbed by the material's translucency
    kShadow,        // towards a point light
    kLightSample,   // towards a point on a spherical light
};
const char* RayKindName(RayKind kind);

// One ray of a sample's tree. Positions and directions are in render space (world.h: the
// eye at the origin).
struct TracedRay {
    RayKind kind = RayKind::kCamera;
    int depth = 1;    // the eye ray is 1; a shadow ray has the depth of the surface it leaves
    int parent = -1;  // index in RayTree::rays(); -1 for the camera ray
    Vec3 origin{0.0f}, direction{0.0f};
    // What the ray's light is multiplied by on its way to the sample: the product of the
    // reflectivities and transparencies from the camera down to it.
    Color weight{1.0f};
    // A camera, reflected or refracted ray: its nearest hit, or none.
    bool hit = false;
    SurfaceHit surface;
    Color local{0.0f};     // the hit surface's own Phong colour, before reflection/refraction
    Color radiance{0.0f};  // what the ray brought back, its children included
    // A shadow ray: the light, the distance to it and the fraction of its light let through.
    uint32_t light = 0;
    float distance = 0;
    Color transmittance{0.0f};
    // What the ray adds to the sample's colour: weight x radiance for a traced ray (its
    // children included), its share of the Phong terms x weight for a shadow ray.
    Color contribution{0.0f};

    // Whether some number of it is NaN or infinite: what a user looks for in a bad pixel.
    bool NonFinite() const;
};

// The ray tree of one camera sample, recorded as an integrator traces it (ray_observer.h):
// every ray in the order traced, each naming its parent. It records sample `sample` of the
// pixel only and ignores the others, which the integrator traces all the same.
class RayTree {
public:
    explicit RayTree(int sample) : sample_(sample) {}

    const std::vector<TracedRay>& rays() const { return rays_; }
    // The sample's colour as traced, and as the image stores it (a non-finite colour is
    // stored as black: the renderer's last line of defence).
    const Color& tracedColor() const { return traced_; }
    const Color& storedColor() const { return stored_; }

    // The observer's calls (ray_observer.h).
    void BeginSample(int sample) { active_ = sample == sample_; }
    void OpenRay(RayKind kind, int depth, const Ray& ray, const Color& weight);
    void RayHit(const SurfaceHit& hit);
    void RayMissed();
    // `diffuse` and `specular` are the ray's share of the light's Phong terms, Ip (N.L) and
    // Ip (N.H)^n over the light's sample count, before kd, ks and the texture.
    void ShadowRay(RayKind kind, uint32_t light, const Vec3& origin, const Vec3& direction,
                   float distance, const Color& transmittance, const Color& diffuse,
                   const Color& specular);
    void Shaded(const Color& texel, const MaterialData& material, const Color& local);
    void CloseRay(const Color& radiance);
    void EndSample(const Color& traced, const Color& stored);

private:
    struct PendingShadow {
        size_t ray;
        Color diffuse, specular;
    };

    int sample_;
    bool active_ = false;
    std::vector<TracedRay> rays_;
    std::vector<int> open_;               // the rays being traced, innermost last
    std::vector<PendingShadow> shadows_;  // of the open surface, until its texel is known
    Color traced_{0.0f}, stored_{0.0f};
};

}  // namespace rayfarm::render
