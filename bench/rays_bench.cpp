// rayfarm-bench-rays: the ray kernel's throughput on three scenes and three ray sets, nearest
// hit and any hit, on 1 and 2 threads, with checksums; side by side with Embree 3 when built
// with -DRAYFARM_BENCH_EMBREE=ON. See bench/NOTES.md for how to read and reproduce it.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include <time.h>

#include "bench/pass_timing.h"
#include "bench/ray_scenes.h"
#include "common/render/bvh.h"
#include "common/render/geometry.h"
#include "common/render/traversal_simd.h"
#include "common/util/stopwatch.h"

#ifdef RAYFARM_BENCH_EMBREE
#include "bench/embree_tracer.h"
#else
namespace rayfarm::bench {
struct RayResult {
    float t = kInfinity;
    uint32_t primitive = 0xffffffffu;
    bool Hit() const { return primitive != 0xffffffffu; }
};
}  // namespace rayfarm::bench
#endif

namespace rayfarm::bench {
namespace {

struct Options {
    int reps = 5;
    RaySetOptions rays;
    std::vector<std::string> scenes = {"bunny", "icosphere", "spheres"};
    std::vector<int> threads = {1, 2};
    std::vector<std::string> sets = {"primary", "diffuse", "shadow"};
    int icosphereLevels = 8;
    uint32_t sphereCount = 100000;
    std::string bunnyPath = std::string(RAYFARM_SOURCE_DIR) + "/scenes/models/bunny.obj";
    bool scaling = false;
    bool embree = true;
    // One build thread, to compare with rayfarm's single-threaded builder.
    std::string embreeConfig = "threads=1";
};

bool gSurface = false;  // --surface

// The nearest-hit query without shading (Geometry::IntersectPrimitive), like rtcIntersect1;
// with --surface, the renderer's full Intersect.
void RayfarmIntersect(const render::Geometry& geometry, const Ray* rays, size_t begin, size_t end,
                      RayResult* results) {
    if (!gSurface) {
        for (size_t i = begin; i < end; ++i) {
            RayResult& r = results[i];
            if (!geometry.IntersectPrimitive(rays[i], r.t, r.primitive)) r = {};
        }
        return;
    }
    for (size_t i = begin; i < end; ++i) {
        render::SurfaceHit hit;
        if (geometry.Intersect(rays[i], hit)) {
            results[i] = {hit.t, hit.primitive};
        } else {
            results[i] = {};
        }
    }
}

void RayfarmOccluded(const render::Geometry& geometry, const Ray* rays, size_t begin, size_t end,
                     uint8_t* occluded) {
    for (size_t i = begin; i < end; ++i) occluded[i] = geometry.Occluded(rays[i]) ? 1 : 0;
}

double GeometricMean(const std::vector<double>& v) {
    double logSum = 0;
    for (const double x : v) logSum += std::log(x);
    return v.empty() ? 0 : std::exp(logSum / double(v.size()));
}

struct Checksum {
    size_t hits = 0;
    uint64_t primitiveSum = 0;  // nearest hit only
};

Checksum Sum(const std::vector<RayResult>& results) {
    Checksum c;
    for (const RayResult& r : results) {
        if (!r.Hit()) continue;
        ++c.hits;
        c.primitiveSum += r.primitive;
    }
    return c;
}

Checksum Sum(const std::vector<uint8_t>& occluded) {
    Checksum c;
    for (const uint8_t o : occluded) c.hits += o;
    return c;
}

// Rays on which two nearest-hit answers disagree: hit against miss, another primitive, or a t
// off by more than a relative 1e-4 (both kernels are single precision; a watertight test and
// Embree's can differ by an ulp or two, and at a shared edge pick either neighbour).
// (unused without Embree)
[[maybe_unused]] size_t Mismatches(const std::vector<RayResult>& a,
                                   const std::vector<RayResult>& b) {
    size_t count = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        const bool hitDiffers = a[i].Hit() != b[i].Hit();
        // Both hit (or hitDiffers already counts it): the same primitive at nearly the same t?
        const bool placeDiffers =
            a[i].Hit() && (a[i].primitive != b[i].primitive ||
                           std::abs(a[i].t - b[i].t) > 1e-4f * std::max(a[i].t, b[i].t));
        if (hitDiffers || placeDiffers) ++count;
    }
    return count;
}

[[maybe_unused]] size_t Mismatches(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
    size_t count = 0;
    for (size_t i = 0; i < a.size(); ++i) count += a[i] != b[i];
    return count;
}

bool gWallClock = false;  // --wall

struct Summary {
    std::vector<double> ratios1;  // rayfarm / Embree throughput, 1 thread, per cell
    double worst1 = 1e30;
    std::string worstCell;
};

void PrintBuildHeader(bool embree) {
    std::printf("\n| scene | primitives | rayfarm build ms | rayfarm B/prim | rayfarm nodes |");
    if (embree) std::printf(" embree build ms | embree B/prim | build ratio | memory ratio |");
    std::printf("\n|---|---:|---:|---:|---:|");
    if (embree) std::printf("---:|---:|---:|---:|");
    std::printf("\n");
}

// One scene as the kernels see it: rayfarm's geometry and, when built in, Embree's tracer.
struct SceneUnderTest {
    render::Geometry geometry;
    render::GeometryStats stats;  // of the last build, with the median build time
#ifdef RAYFARM_BENCH_EMBREE
    std::unique_ptr<EmbreeTracer> embree;
#endif
};

// Builds `scene` --reps times and prints the build table; the last build traces the rays.
// Builds are timed like the rays: --reps of each, rayfarm's and Embree's in turn, medians.
// One build of each moved by up to 1.5x with what the process had allocated and freed
// before it (fresh pages fault, reused ones do not).
void BuildScene(const BenchScene& scene, const Options& options, bool withEmbree,
                SceneUnderTest& built) {
    std::vector<double> buildSeconds, embreeBuildSeconds;
    for (int rep = 0; rep < options.reps; ++rep) {
        built.geometry = render::Geometry();
        scene.AddTo(built.geometry);
        // CPU time like Embree's (see EmbreeTracer); Stats() has the wall-clock time.
        const double start = ProcessCpuSeconds();
        built.geometry.Build();
        buildSeconds.push_back(ProcessCpuSeconds() - start);
#ifdef RAYFARM_BENCH_EMBREE
        if (options.embree) {
            built.embree.reset();
            built.embree = std::make_unique<EmbreeTracer>(scene, options.embreeConfig);
            embreeBuildSeconds.push_back(built.embree->BuildSeconds());
        }
#endif
    }
    built.stats = built.geometry.Stats();
    built.stats.buildSeconds = Median(buildSeconds);
    const render::GeometryStats& stats = built.stats;
    const size_t primitives = scene.Primitives();

    std::printf("\n### %s\n", scene.name.c_str());
    PrintBuildHeader(withEmbree);
    std::printf("| %s | %zu | %.1f | %.1f | %zu |", scene.name.c_str(), primitives,
                1e3 * stats.buildSeconds, double(stats.bvhBytes) / double(primitives),
                stats.bvhNodes);
#ifdef RAYFARM_BENCH_EMBREE
    if (built.embree) {
        const double embreeSeconds = Median(embreeBuildSeconds);
        std::printf(" %.1f | %.1f | %.2f | %.2f |", 1e3 * embreeSeconds,
                    double(built.embree->BvhBytes()) / double(primitives),
                    stats.buildSeconds / embreeSeconds,
                    double(stats.bvhBytes) / double(built.embree->BvhBytes()));
    }
#endif
    std::printf("\n\n");
    std::fflush(stdout);
}

void PrintRayHeader(const Options& options, bool withEmbree) {
    std::printf("| scene | rays | query | count | hits | prim sum |");
    for (const int t : options.threads) std::printf(" rayfarm %dT Mrays/s |", t);
    if (withEmbree) {
        for (const int t : options.threads) std::printf(" embree %dT |", t);
        for (const int t : options.threads) std::printf(" ratio %dT |", t);
        std::printf(" mismatches |");
    }
    std::printf("\n|---|---|---|---:|---:|---:|");
    for (size_t i = 0; i < options.threads.size() * (withEmbree ? 3 : 1); ++i) std::printf("---:|");
    if (withEmbree) std::printf("---:|");
    std::printf("\n");
}

// One cell of the ray table: a ray set, nearest or any hit, on every thread count.
struct Cell {
    Checksum checksum;
    std::vector<double> rayfarmSeconds, embreeSeconds;  // by thread count
    size_t mismatches = 0;                              // rayfarm against Embree
};

Cell MeasureCell(const SceneUnderTest& built, const Options& options, const std::vector<Ray>& rays,
                 bool anyHit) {
    const size_t n = rays.size();
    std::vector<RayResult> nearest(anyHit ? 0 : n);
    std::vector<uint8_t> occluded(anyHit ? n : 0);
    const auto rayfarmPass = [&](size_t b, size_t e) {
        if (anyHit) {
            RayfarmOccluded(built.geometry, rays.data(), b, e, occluded.data());
        } else {
            RayfarmIntersect(built.geometry, rays.data(), b, e, nearest.data());
        }
    };
    ParallelFor(2, n, rayfarmPass);
    Cell cell;
    cell.checksum = anyHit ? Sum(occluded) : Sum(nearest);
#ifdef RAYFARM_BENCH_EMBREE
    std::vector<RayResult> embreeNearest(anyHit ? 0 : n);
    std::vector<uint8_t> embreeOccluded(anyHit ? n : 0);
    const auto embreePass = [&](size_t b, size_t e) {
        if (anyHit) {
            built.embree->Occluded(rays.data(), b, e, embreeOccluded.data());
        } else {
            built.embree->Intersect(rays.data(), b, e, embreeNearest.data());
        }
    };
    if (built.embree) {
        ParallelFor(2, n, embreePass);
        cell.mismatches =
            anyHit ? Mismatches(occluded, embreeOccluded) : Mismatches(nearest, embreeNearest);
    }
#endif
    for (const int threads : options.threads) {
        // Alternate the two kernels rep by rep, so that a slow phase of the machine hits both
        // alike.
        std::vector<double> ours, theirs;
        for (int r = 0; r < options.reps; ++r) {
            ours.push_back(TimePass(threads, n, 1, gWallClock, rayfarmPass));
#ifdef RAYFARM_BENCH_EMBREE
            if (built.embree) theirs.push_back(TimePass(threads, n, 1, gWallClock, embreePass));
#endif
        }
        cell.rayfarmSeconds.push_back(Median(ours));
        if (!theirs.empty()) cell.embreeSeconds.push_back(Median(theirs));
    }
    return cell;
}

// Prints the cell's row; the 1-thread ratios to Embree go into `summary`.
void PrintCell(const std::string& cellName, const Options& options, size_t n, const Cell& cell,
               bool withEmbree, Summary& summary) {
    for (const double s : cell.rayfarmSeconds) std::printf(" %.2f |", 1e-6 * double(n) / s);
    if (withEmbree) {
        for (const double s : cell.embreeSeconds) std::printf(" %.2f |", 1e-6 * double(n) / s);
        for (size_t t = 0; t < cell.embreeSeconds.size(); ++t) {
            const double ratio = cell.embreeSeconds[t] / cell.rayfarmSeconds[t];
            std::printf(" %.2f |", ratio);
            if (options.threads[t] == 1) {
                summary.ratios1.push_back(ratio);
                if (ratio < summary.worst1) {
                    summary.worst1 = ratio;
                    summary.worstCell = cellName;
                }
            }
        }
        std::printf(" %zu (%.4f%%) |", cell.mismatches,
                    n ? 100.0 * double(cell.mismatches) / double(n) : 0.0);
    }
    std::printf("\n");
    std::fflush(stdout);
}

void RunScene(const BenchScene& scene, const Options& options, Summary& summary) {
    const bool withEmbree = options.embree && RAYFARM_HAVE_EMBREE;
    SceneUnderTest built;
    BuildScene(scene, options, withEmbree, built);

    util::Stopwatch rayStopwatch;
    const RaySets sets = MakeRaySets(scene, built.geometry, options.rays);
    std::fprintf(stderr, "%s: rays made in %.1f s\n", scene.name.c_str(), rayStopwatch.Seconds());
    PrintRayHeader(options, withEmbree);

    const std::pair<const char*, const std::vector<Ray>*> raySets[] = {
        {"primary", &sets.primary}, {"diffuse", &sets.diffuse}, {"shadow", &sets.shadow}};
    for (const auto& [setName, raysPtr] : raySets) {
        if (std::find(options.sets.begin(), options.sets.end(), setName) == options.sets.end()) {
            continue;
        }
        const std::vector<Ray>& rays = *raysPtr;
        for (const bool anyHit : {false, true}) {
            const Cell cell = MeasureCell(built, options, rays, anyHit);
            std::printf("| %s | %s | %s | %zu | %zu | %llu |", scene.name.c_str(), setName,
                        anyHit ? "any" : "closest", rays.size(), cell.checksum.hits,
                        static_cast<unsigned long long>(cell.checksum.primitiveSum));
            PrintCell(scene.name + " " + setName + (anyHit ? " any" : " closest"), options,
                      rays.size(), cell, withEmbree, summary);
        }
    }
}

// Nearest-hit time of primary rays against triangle count (icosphere levels 3..8) and against
// pixels x samples; both on 1 thread.
void RunScaling(const Options& options) {
    std::printf("\n### Scaling: primary rays, nearest hit, 1 thread, %dx%d x %dx%d samples\n",
                options.rays.width, options.rays.height, options.rays.samplesPerSide,
                options.rays.samplesPerSide);
    std::printf("| triangles | build ms | ns/ray | hits |\n|---:|---:|---:|---:|\n");
    for (int level = 3; level <= 8; ++level) {
        const BenchScene scene = DisplacedIcosphere(level);
        render::Geometry geometry;
        scene.AddTo(geometry);
        geometry.Build();
        const RaySets sets = MakeRaySets(scene, geometry, options.rays);
        std::vector<RayResult> results(sets.primary.size());
        const auto pass = [&](size_t b, size_t e) {
            RayfarmIntersect(geometry, sets.primary.data(), b, e, results.data());
        };
        const double s = TimePass(1, sets.primary.size(), options.reps, gWallClock, pass);
        std::printf("| %zu | %.1f | %.1f | %zu |\n", scene.Primitives(),
                    1e3 * geometry.Stats().buildSeconds, 1e9 * s / double(sets.primary.size()),
                    Sum(results).hits);
        std::fflush(stdout);
    }

    std::printf("\n| icosphere 81,920 triangles: pixels | samples/pixel | rays | ms | ns/ray |\n");
    std::printf("|---:|---:|---:|---:|---:|\n");
    const BenchScene scene = DisplacedIcosphere(6);
    render::Geometry geometry;
    scene.AddTo(geometry);
    geometry.Build();
    const std::pair<int, int> configs[] = {{128, 4}, {256, 4}, {512, 4}, {1024, 4},
                                           {512, 1}, {512, 2}, {512, 8}};
    for (const auto& [size, side] : configs) {
        RaySetOptions rayOptions = options.rays;
        rayOptions.width = rayOptions.height = size;
        rayOptions.samplesPerSide = side;
        const RaySets sets = MakeRaySets(scene, geometry, rayOptions);
        std::vector<RayResult> results(sets.primary.size());
        const auto pass = [&](size_t b, size_t e) {
            RayfarmIntersect(geometry, sets.primary.data(), b, e, results.data());
        };
        const double s = TimePass(1, sets.primary.size(), options.reps, gWallClock, pass);
        std::printf("| %dx%d | %d | %zu | %.1f | %.1f |\n", size, size, side * side,
                    sets.primary.size(), 1e3 * s, 1e9 * s / double(sets.primary.size()));
        std::fflush(stdout);
    }
}

void AddOptions(CLI::App& app, Options& options) {
    app.add_option("--reps", options.reps, "timed passes per cell; the median is printed");
    app.add_option("--width", options.rays.width);
    app.add_option("--height", options.rays.height);
    app.add_option("--samples-per-side", options.rays.samplesPerSide, "jittered NxN per pixel");
    app.add_option("--scene", options.scenes, "bunny, icosphere, spheres");
    app.add_option("--threads", options.threads);
    app.add_option("--sets", options.sets, "primary, diffuse, shadow");
    app.add_option("--icosphere-levels", options.icosphereLevels, "8: 1,310,720 triangles");
    app.add_option("--spheres", options.sphereCount);
    app.add_option("--bunny", options.bunnyPath);
    app.add_flag("--scaling", options.scaling, "time against primitives and pixels x samples");
    app.add_flag("!--no-embree", options.embree, "skip Embree even when built in");
    app.add_option("--embree-config", options.embreeConfig,
                   "rtcNewDevice config, e.g. threads=1,isa=sse4.2 for Embree's SSE kernels");
    app.add_flag("--surface", gSurface,
                 "nearest hit with the full SurfaceHit (position, normals, uv)");
    app.add_flag("--wall", gWallClock, "time 1-thread passes by the wall clock, not CPU time");
}

void PrintPreamble(const Options& options) {
    std::printf("# rayfarm-bench-rays: %dx%d pixels, %dx%d jittered samples, %d reps (median)\n",
                options.rays.width, options.rays.height, options.rays.samplesPerSide,
                options.rays.samplesPerSide, options.reps);
    std::printf("rayfarm: %d-wide BVH, %s node test (RAYFARM_SIMD=sse forces SSE)\n",
                render::kBvhWidth, render::TraversalSimdName(render::DefaultTraversalSimd()));
    std::printf("timing: %s\n",
                gWallClock ? "wall clock" : "1 thread: thread CPU time; 2 threads: wall clock");
    if (RAYFARM_HAVE_EMBREE && options.embree) {
        std::printf("Embree: rtcNewDevice(\"%s\"), medium quality\n", options.embreeConfig.c_str());
    } else {
        std::printf("Embree: not used (build with -DRAYFARM_BENCH_EMBREE=ON)\n");
    }
}

// The scene --scene names; an error for a bunny that cannot be read or an unknown name.
Expected<BenchScene> MakeScene(const std::string& name, const Options& options) {
    if (name == "bunny") return LoadBunny(options.bunnyPath);
    if (name == "icosphere") return DisplacedIcosphere(options.icosphereLevels);
    if (name == "spheres") return RandomSpheres(options.sphereCount);
    return Status::Error("unknown scene " + name);
}

int Run(int argc, char** argv) {
    Options options;
    CLI::App app{"rayfarm ray-kernel benchmark (bench/NOTES.md)"};
    AddOptions(app, options);
    CLI11_PARSE(app, argc, argv);

    PrintPreamble(options);
    if (options.scaling) {
        RunScaling(options);
        return 0;
    }
    Summary summary;
    for (const std::string& name : options.scenes) {
        Expected<BenchScene> scene = MakeScene(name, options);
        if (!scene) {
            std::fprintf(stderr, "%s\n", scene.status().message().c_str());
            return 1;
        }
        RunScene(*scene, options, summary);
    }
    if (!summary.ratios1.empty()) {
        std::printf(
            "\nrayfarm/Embree on 1 thread: geometric mean %.2f (goal >= 0.8), worst %.2f "
            "(%s; goal >= 0.6)\n",
            GeometricMean(summary.ratios1), summary.worst1, summary.worstCell.c_str());
    }
    return 0;
}

}  // namespace
}  // namespace rayfarm::bench

// Exceptions (a bad flag CLI11 cannot parse, a failed allocation): caught here, with the reason.
int main(int argc, char** argv) {
    try {
        return rayfarm::bench::Run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rayfarm-bench-rays: %s\n", e.what());
        return 1;
    }
}
