#include "bench/embree_tracer.h"

#include <embree3/rtcore.h>

#include <atomic>
#include <cstdio>
#include <vector>

#include <time.h>
#include "common/util/check.h"

namespace rayfarm::bench {
namespace {

// Net bytes Embree holds, from its memory monitor callback.
bool CountBytes(void* user, ssize_t bytes, bool /*post*/) {
    static_cast<std::atomic<int64_t>*>(user)->fetch_add(int64_t(bytes));
    return true;
}

void ReportError(void* /*user*/, RTCError code, const char* message) {
    std::fprintf(stderr, "embree error %d: %s\n", int(code), message ? message : "");
}

}  // namespace

struct EmbreeTracer::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::atomic<int64_t> bytes{0};
    // Embree reads vertices with 16-byte loads, so the arrays it shares end with padding.
    std::vector<float> vertices;
};

EmbreeTracer::EmbreeTracer(const BenchScene& scene, const std::string& config)
    : impl_(std::make_unique<Impl>()) {
    Impl& e = *impl_;
    e.device = rtcNewDevice(config.c_str());
    RAYFARM_CHECK(e.device != nullptr);
    rtcSetDeviceErrorFunction(e.device, ReportError, nullptr);
    rtcSetDeviceMemoryMonitorFunction(e.device, CountBytes, &e.bytes);
    e.scene = rtcNewScene(e.device);
    rtcSetSceneBuildQuality(e.scene, RTC_BUILD_QUALITY_MEDIUM);

    RTCGeometry geometry;
    if (!scene.indices.empty()) {
        geometry = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_TRIANGLE);
        e.vertices.reserve(3 * scene.positions.size() + 1);
        for (const Vec3& p : scene.positions) e.vertices.insert(e.vertices.end(), {p.x, p.y, p.z});
        e.vertices.push_back(0.0f);
        rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                   e.vertices.data(), 0, 3 * sizeof(float), scene.positions.size());
        rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                   scene.indices.data(), 0, 3 * sizeof(uint32_t),
                                   scene.indices.size() / 3);
    } else {
        geometry = rtcNewGeometry(e.device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
        e.vertices.reserve(4 * scene.centers.size());
        for (size_t i = 0; i < scene.centers.size(); ++i) {
            const Vec3& c = scene.centers[i];
            e.vertices.insert(e.vertices.end(), {c.x, c.y, c.z, scene.radii[i]});
        }
        rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                   e.vertices.data(), 0, 4 * sizeof(float), scene.centers.size());
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(e.scene, geometry);
    rtcReleaseGeometry(geometry);

    const int64_t before = e.bytes.load();
    // Process CPU time: the build's own work even on a busy machine, whichever thread does it.
    timespec start{}, end{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &start);
    rtcCommitScene(e.scene);
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &end);
    buildSeconds_ = double(end.tv_sec - start.tv_sec) + 1e-9 * double(end.tv_nsec - start.tv_nsec);
    bvhBytes_ = e.bytes.load() - before;
    // Embree's triangle leaves hold copies of the vertices (Triangle4), but its sphere leaves
    // hold indices into the shared array, which the traversal reads; rayfarm copies spheres
    // into its leaves and counts them, so the shared array counts here too.
    if (scene.indices.empty()) bvhBytes_ += int64_t(4 * sizeof(float) * scene.centers.size());
}

EmbreeTracer::~EmbreeTracer() {
    if (impl_->scene) rtcReleaseScene(impl_->scene);
    if (impl_->device) rtcReleaseDevice(impl_->device);
}

namespace {

void ToEmbree(const Ray& ray, RTCRay& r) {
    r.org_x = ray.origin.x;
    r.org_y = ray.origin.y;
    r.org_z = ray.origin.z;
    r.tnear = 0.0f;
    r.dir_x = ray.direction.x;
    r.dir_y = ray.direction.y;
    r.dir_z = ray.direction.z;
    r.time = 0.0f;
    r.tfar = ray.tMax;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
}

}  // namespace

void EmbreeTracer::Intersect(const Ray* rays, size_t begin, size_t end, RayResult* results) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (size_t i = begin; i < end; ++i) {
        RTCRayHit rayHit;
        ToEmbree(rays[i], rayHit.ray);
        rayHit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rayHit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(impl_->scene, &context, &rayHit);
        if (rayHit.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
            results[i] = {rayHit.ray.tfar, rayHit.hit.primID};
        } else {
            results[i] = {};
        }
    }
}

void EmbreeTracer::Occluded(const Ray* rays, size_t begin, size_t end, uint8_t* occluded) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (size_t i = begin; i < end; ++i) {
        RTCRay ray;
        ToEmbree(rays[i], ray);
        rtcOccluded1(impl_->scene, &context, &ray);
        // Embree marks an occluded ray by setting tfar to -inf.
        occluded[i] = ray.tfar < 0.0f ? 1 : 0;
    }
}

}  // namespace rayfarm::bench
