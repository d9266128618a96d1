#include "common/render/adaptive_sampling.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include "common/render/integrator.h"
#include "common/render/progressive_point.h"
#include "common/render/tile_renderer.h"
#include "common/util/sanitizer.h"

// A sanitizer's run-time (make tsan, make fuzz) defines operator new itself, and a second
// definition does not link: such a build counts nothing, and the test that counts skips.
#if defined(RAYFARM_THREAD_SANITIZER) || defined(RAYFARM_ADDRESS_SANITIZER)
#define RAYFARM_SANITIZER_OWNS_NEW 1
#endif

// Every allocation of this test program is counted, so a test can say that sampling more
// allocates nothing more. Counting changes nothing else.
namespace {
std::atomic<long long> gAllocations{0};
}  // namespace

#ifndef RAYFARM_SANITIZER_OWNS_NEW
// GCC sees malloc's block handed out by a replaced operator new and freed by the matching
// replaced delete, and warns of a mismatch that is not one.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(size_t size) {
    gAllocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
#endif

namespace rayfarm::render {
namespace {

bool SameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(PassLimits, SampleCountsRoundUpToWholeGridsAndNeverBelowTwo) {
    const PassLimits twoByTwo = PassLimitsOf(AdaptiveSampling{0.01f, 8, 64}, 2);
    EXPECT_EQ(twoByTwo.minPasses, 2);
    EXPECT_EQ(twoByTwo.maxPasses, 16);
    const PassLimits fourByFour = PassLimitsOf(AdaptiveSampling{0.01f, 1, 20}, 4);
    EXPECT_EQ(fourByFour.minPasses, 2);  // the estimate needs two passes to compare
    EXPECT_EQ(fourByFour.maxPasses, 2);
    const PassLimits threeByThree = PassLimitsOf(AdaptiveSampling{0.01f, 30, 10}, 3);
    EXPECT_EQ(threeByThree.minPasses, 4);  // 30 samples are 3.3 grids of 9
    EXPECT_EQ(threeByThree.maxPasses, 4);  // a maximum below the minimum is the minimum
}

TEST(PassLimits, APixelGoesOnWhileNoisyUpToTheMaximum) {
    const PassLimits limits = PassLimitsOf(AdaptiveSampling{0.01f, 8, 16}, 2);
    EXPECT_TRUE(limits.WantsAnother(1, 0.0f));    // below the minimum, whatever the noise
    EXPECT_FALSE(limits.WantsAnother(2, 0.01f));  // at the threshold: done
    EXPECT_TRUE(limits.WantsAnother(2, 0.02f));
    EXPECT_TRUE(limits.WantsAnother(3, 0.02f));
    EXPECT_FALSE(limits.WantsAnother(4, 1.0f));  // the maximum
}

TEST(ProgressivePoint, PassZeroIsTheUniformRendersNumber) {
    for (const uint64_t bits : {uint64_t(0), uint64_t(0x0123456789abcdefULL), ~uint64_t(0)}) {
        const util::Uniform2 uniform = util::ToUniform2(bits);
        const util::Uniform2 first = ProgressivePoint::Get(bits, 0);
        EXPECT_TRUE(SameBits(uniform.u, first.u) && SameBits(uniform.v, first.v));
    }
}

// The first 2^m passes of a decision put one point in each of 2^m equal boxes of every shape
// (a (0,m,2)-net): checked for 16 passes over the 1x16, 2x8, 4x4, 8x2 and 16x1 boxes.
TEST(ProgressivePoint, PassesStratifyTheirDecision) {
    for (const uint64_t bits : {uint64_t(7), uint64_t(0xfeedfacecafef00dULL)}) {
        for (int columnsLog = 0; columnsLog <= 4; ++columnsLog) {
            const int columns = 1 << columnsLog, rows = 16 / columns;
            std::vector<int> hits(16, 0);
            for (uint32_t pass = 0; pass < 16; ++pass) {
                const util::Uniform2 p = ProgressivePoint::Get(bits, pass);
                ASSERT_TRUE(p.u >= 0.0f && p.u < 1.0f && p.v >= 0.0f && p.v < 1.0f);
                ++hits[size_t(int(p.v * float(rows)) * columns + int(p.u * float(columns)))];
            }
            for (int h : hits) EXPECT_EQ(h, 1) << columns << " x " << rows;
        }
    }
}

TEST(PixelNoise, AnEdgeBetweenCellsIsNotNoiseButWhatChangesFromPassToPassIs) {
    PixelNoise noise(2);
    const Color edge[4] = {Color(1.0f), Color(0.0f), Color(1.0f), Color(0.0f)};
    noise.AddPass(edge);
    EXPECT_TRUE(std::isinf(noise.StandardError()));  // one pass: no spread to see
    noise.AddPass(edge);
    EXPECT_EQ(noise.StandardError(), 0.0f);
    EXPECT_EQ(noise.CellMean(0), Color(1.0f));
    // Cell 0 takes 1 then 0 in the red channel: its deviations are +-0.5, a pooled variance
    // of 0.5 / (4 cells x 1), and the mean of 8 samples has variance 0.125 / 8.
    noise.Reset();
    const Color first[4] = {Color(1, 0, 0), Color(0.0f), Color(0.0f), Color(0.0f)};
    const Color second[4] = {Color(0.0f), Color(0.0f), Color(0.0f), Color(0.0f)};
    noise.AddPass(first);
    noise.AddPass(second);
    EXPECT_FLOAT_EQ(noise.StandardError(), float(std::sqrt(0.125 / 8)));
    EXPECT_EQ(noise.CellMean(0), Color(0.5f, 0, 0));
}

// The estimate is a function of the pixel's samples alone: after any other pixel, Reset
// leaves nothing behind, so the same samples give the same bits and the same decision.
TEST(PixelNoise, TheEstimateDependsOnlyOnThePixelsOwnSamples) {
    std::vector<Color> passA(9), passB(9), other(9);
    for (int c = 0; c < 9; ++c) {
        passA[size_t(c)] = Color(0.1f * float(c), 0.3f, 0.7f / float(c + 1));
        passB[size_t(c)] = Color(0.05f * float(c), 0.31f, 0.2f);
        other[size_t(c)] = Color(9.0f * float(c), 100.0f, 0.0f);
    }
    PixelNoise fresh(3), reused(3);
    fresh.AddPass(passA.data());
    fresh.AddPass(passB.data());
    for (int pass = 0; pass < 5; ++pass) reused.AddPass(other.data());
    reused.Reset();
    reused.AddPass(passA.data());
    reused.AddPass(passB.data());
    EXPECT_TRUE(SameBits(fresh.StandardError(), reused.StandardError()));
    EXPECT_EQ(fresh.passes(), reused.passes());
    for (int c = 0; c < 9; ++c) EXPECT_EQ(fresh.CellMean(c), reused.CellMean(c));
}

// A mirror sphere in front of a large spherical light's penumbra on the background: some
// pixels are flat, some noisy.
World SoftLitSphereWorld() {
    World world;
    MaterialData glossy;
    glossy.kd = Color(0.5f);
    glossy.ks = Color(0.2f);
    glossy.phongExponent = 20;
    glossy.reflectivity = Color(0.4f);
    glossy.gloss = 0.3f;
    world.materials = {glossy};
    world.geometry.AddSphere(Vec3(0, 0, -5), 1.0f, 0);
    world.geometry.Build();
    world.lights.push_back({Vec3(-3, 4, -2), 1.5f, Color(0.9f)});
    world.background = Color(0.1f, 0.2f, 0.4f);
    world.ambient = Color(0.05f);
    return world;
}

RenderSettings Adaptive(float threshold) {
    RenderSettings s;
    s.width = 24;
    s.height = 18;
    s.samplesPerAxis = 2;
    s.tileSize = 8;
    s.adaptive = AdaptiveSampling{threshold, 8, 64};
    return s;
}

// Tracing more samples allocates nothing more: a tile's allocations are its result's, the
// same whether its pixels take the fewest passes or the most.
TEST(AdaptiveTileRenderer, SamplingMoreAllocatesNothingMore) {
#ifdef RAYFARM_SANITIZER_OWNS_NEW
    GTEST_SKIP() << "a sanitizer's operator new cannot be replaced to count allocations";
#endif
    const World world = SoftLitSphereWorld();
    TileRenderer fewest(world, Adaptive(1.0f));
    // Below any threshold the table admits: even a flat pixel takes every pass.
    TileRenderer most(world, Adaptive(-1.0f));
    RenderSettings uniformSettings = Adaptive(0);
    uniformSettings.adaptive.reset();
    TileRenderer uniform(world, uniformSettings);
    const int tile = 4;  // an inner tile, with band pixels on every side
    auto allocationsOf = [&](TileRenderer& renderer, uint64_t& cameraRays) {
        (void)renderer.Render(tile);  // the scratch buffers take their size
        const long long before = gAllocations.load();
        const TileResult result = renderer.Render(tile);
        const long long after = gAllocations.load();
        cameraRays = result.rays.camera;
        return after - before;
    };
    uint64_t raysFewest = 0, raysMost = 0, raysUniform = 0;
    const long long allocationsFewest = allocationsOf(fewest, raysFewest);
    EXPECT_EQ(allocationsOf(most, raysMost), allocationsFewest);
    EXPECT_EQ(allocationsOf(uniform, raysUniform), allocationsFewest);
    EXPECT_EQ(raysMost, 8 * raysFewest);  // 16 passes against 2
    EXPECT_EQ(raysFewest, 2 * raysUniform);
}

// The passes TileRenderer gives a pixel are those its own samples call for, found here by
// sampling the pixel alone with the integrator and PixelNoise.
TEST(AdaptiveTileRenderer, APixelTakesThePassesItsOwnSamplesCallFor) {
    const World world = SoftLitSphereWorld();
    RenderSettings settings = Adaptive(0.004f);
    settings.filter = FilterKind::kBox;  // a tile traces its own pixels only
    const PassLimits limits = PassLimitsOf(*settings.adaptive, settings.samplesPerAxis);
    Integrator integrator(world, settings);
    TileRenderer renderer(world, settings);
    std::vector<Color> radiance(4);
    std::vector<int> passesSeen(size_t(limits.maxPasses) + 1, 0);
    for (int t = 0; t < renderer.layout().tileCount(); ++t) {
        const TileResult result = renderer.Render(t);
        uint64_t expected = 0;
        for (int py = result.rect.y0; py < result.rect.y1; ++py) {
            for (int px = result.rect.x0; px < result.rect.x1; ++px) {
                PixelNoise noise(2);
                RayCounts rays;
                do {
                    integrator.SamplePixel(px, py, radiance.data(), rays, noise.passes());
                    noise.AddPass(radiance.data());
                } while (limits.WantsAnother(noise.passes(), noise.StandardError()));
                expected += rays.camera;
                ++passesSeen[size_t(noise.passes())];
            }
        }
        EXPECT_EQ(result.rays.camera, expected) << "tile " << t;
    }
    // Both ends are reached: flat background at the minimum, the sphere's gloss beyond it.
    EXPECT_GT(passesSeen[2], 0);
    int beyond = 0;
    for (size_t p = 3; p < passesSeen.size(); ++p) beyond += passesSeen[p];
    EXPECT_GT(beyond, 0);
}

}  // namespace
}  // namespace rayfarm::render
