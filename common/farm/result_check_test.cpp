#include "common/farm/result_check.h"

#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <memory>

#include "common/render/tile_renderer.h"
#include "common/render/world.h"
#include "common/scene/build_world.h"
#include "common/scene/load_scene.h"

namespace rayfarm::farm {
namespace {

// Glass in front of a mirror under a spherical and a point light: every kind of ray, deep
// trees and shadow rays through see-through surfaces, so the ray bound is tried where it is
// tightest.
constexpr const char* kScene =
    "camera { eye 0 1 5  look_at 0 0.5 0 }\n"
    "material glass { kd 0.05  reflect 0.1  transparency 0.85  ior 1.5 }\n"
    "material mirror { kd 0.1  reflect 0.8 }\n"
    "material matte { kd 0.7 }\n"
    "plane { point 0 0 0  normal 0 1 0  material matte }\n"
    "sphere { center -0.6 0.6 0  radius 0.6  material glass }\n"
    "sphere { center 0.7 0.5 -0.8  radius 0.5  material mirror }\n"
    "light { center 2 4 3  radius 0.5 }\n"
    "light { center -3 3 2 }\n";

class ResultCheckTest : public ::testing::Test {
protected:
    void SetUp() override {
        settings_.width = 24;
        settings_.height = 18;
        settings_.samplesPerAxis = 3;
        settings_.tileSize = 8;
        settings_.maxDepth = 3;
        settings_.lightSamples = 2;
        scene::MemoryFileSource files(std::map<std::string, std::string>{{"scene.sdl", kScene}});
        Expected<scene::Scene> scene =
            scene::LoadScene("scene.sdl", scene::SceneFormat::kSdl, files);
        ASSERT_TRUE(scene.ok()) << scene.status().message();
        lights_ = scene->lights.size();
        Expected<render::World> world = scene::BuildWorld(*scene, files);
        ASSERT_TRUE(world.ok()) << world.status().message();
        world_ = std::make_unique<render::World>(std::move(*world));
        renderer_ = std::make_unique<render::TileRenderer>(*world_, settings_);
        check_ = std::make_unique<ResultCheck>(renderer_->layout(), settings_, lights_);
    }

    render::RenderSettings settings_;
    size_t lights_ = 0;
    std::unique_ptr<render::World> world_;
    std::unique_ptr<render::TileRenderer> renderer_;
    std::unique_ptr<ResultCheck> check_;
};

TEST_F(ResultCheckTest, EveryRealTileIsAccepted) {
    render::RayCounts total;
    for (int tile = 0; tile < renderer_->layout().tileCount(); ++tile) {
        const render::TileResult result = renderer_->Render(tile);
        EXPECT_TRUE(check_->Check(result, tile).ok()) << check_->Check(result, tile).message();
        total += result.rays;
    }
    // The scene really exercises every bound.
    EXPECT_GT(total.shadow, total.camera);
    EXPECT_GT(total.reflection, 0u);
    EXPECT_GT(total.refraction, 0u);
}

TEST_F(ResultCheckTest, AResultForAnotherTileOrRectangleIsRejected) {
    render::TileResult result = renderer_->Render(4);
    EXPECT_FALSE(check_->Check(result, 3).ok());
    EXPECT_FALSE(check_->Check(result, -1).ok());
    result.rect.x1 += 1;
    EXPECT_FALSE(check_->Check(result, 4).ok());
}

TEST_F(ResultCheckTest, WrongCountsAreRejected) {
    const render::TileResult real = renderer_->Render(4);
    render::TileResult result = real;
    result.interiorPixels.pop_back();
    EXPECT_FALSE(check_->Check(result, 4).ok());
    result = real;
    result.borderPartials.push_back(Color(0.0f));
    EXPECT_FALSE(check_->Check(result, 4).ok());
}

TEST_F(ResultCheckTest, NonFiniteOrNegativeValuesAreRejected) {
    const render::TileResult real = renderer_->Render(4);
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(),
                         std::numeric_limits<float>::infinity(), -1e-30f};
    for (float value : bad) {
        render::TileResult result = real;
        result.interiorPixels[3].y = value;
        EXPECT_FALSE(check_->Check(result, 4).ok()) << value;
        result = real;
        result.borderPartials.back().z = value;
        EXPECT_FALSE(check_->Check(result, 4).ok()) << value;
        result = real;
        result.seconds = value;
        EXPECT_FALSE(check_->Check(result, 4).ok()) << value;
    }
    render::TileResult zero = real;
    zero.interiorPixels[0] = Color(-0.0f);  // a black pixel may carry a sign
    EXPECT_TRUE(check_->Check(zero, 4).ok());
}

TEST_F(ResultCheckTest, RayCountsOutsideTheSettingsAreRejected) {
    const render::TileResult real = renderer_->Render(4);
    const uint64_t camera = uint64_t(renderer_->layout().Tile(4).pixels()) * 9;
    ASSERT_EQ(real.rays.camera, camera);
    render::TileResult result = real;
    result.rays.camera += 1;
    EXPECT_FALSE(check_->Check(result, 4).ok());
    result = real;
    result.rays.camera = 0;
    EXPECT_FALSE(check_->Check(result, 4).ok());
    // At max depth 3 a camera ray leads to at most 3 reflection rays and 7 shades, each with
    // at most 2 lights x 2 samples x 65 counted shadow rays.
    result = real;
    result.rays.reflection = camera * 3;
    EXPECT_TRUE(check_->Check(result, 4).ok());
    result.rays.reflection += 1;
    EXPECT_FALSE(check_->Check(result, 4).ok());
    result = real;
    result.rays.shadow = camera * 7 * 2 * 2 * 65 + 1;
    EXPECT_FALSE(check_->Check(result, 4).ok());
    result = real;
    result.rays.refraction = std::numeric_limits<uint64_t>::max();
    EXPECT_FALSE(check_->Check(result, 4).ok());
}

// An adaptive tile traces whole grids per pixel, between the fewest passes and the most.
TEST_F(ResultCheckTest, AdaptiveCameraRaysAreWholeGridsWithinThePasses) {
    render::RenderSettings adaptive = settings_;
    adaptive.adaptive = render::AdaptiveSampling{0.01f, 18, 90};  // 2 to 10 grids of 9
    render::TileRenderer adaptiveRenderer(*world_, adaptive);
    const ResultCheck check(adaptiveRenderer.layout(), adaptive, lights_);
    for (int tile = 0; tile < adaptiveRenderer.layout().tileCount(); ++tile) {
        const render::TileResult result = adaptiveRenderer.Render(tile);
        EXPECT_TRUE(check.Check(result, tile).ok()) << check.Check(result, tile).message();
    }
    const render::TileResult real = adaptiveRenderer.Render(4);
    const uint64_t grid = uint64_t(adaptiveRenderer.layout().Tile(4).pixels()) * 9;
    render::TileResult result = real;
    for (const uint64_t camera : {grid * 2, grid * 10, grid * 2 + 9}) {
        result.rays.camera = camera;
        EXPECT_TRUE(check.Check(result, 4).ok()) << camera;
    }
    for (const uint64_t camera : {grid, grid * 2 - 9, grid * 10 + 9, grid * 2 + 1}) {
        result.rays.camera = camera;
        EXPECT_FALSE(check.Check(result, 4).ok()) << camera;
    }
}

}  // namespace
}  // namespace rayfarm::farm
