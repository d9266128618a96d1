#include "common/scene/scene_counts.h"

#include <gtest/gtest.h>

namespace rayfarm::scene {
namespace {

TEST(CountScene, CountsTrianglesOfEveryMeshAndEachTextureOnce) {
    Scene s;
    s.spheres.resize(2);
    s.cones.resize(1);
    s.planes.resize(3);
    s.lights.resize(2);
    Mesh quad;
    quad.indices = {0, 1, 2, 0, 2, 3};
    Mesh triangle;
    triangle.indices = {0, 1, 2};
    s.meshes = {quad, triangle};
    for (const char* path : {"a.png", "b.png", "a.png"}) {
        Material m;
        m.texture = TextureRef{path};
        s.materials.push_back(m);
    }
    s.materials.emplace_back();  // untextured
    const SceneCounts counts = CountScene(s);
    EXPECT_EQ(counts.spheres, 2u);
    EXPECT_EQ(counts.triangles, 3u);
    EXPECT_EQ(counts.cones, 1u);
    EXPECT_EQ(counts.planes, 3u);
    EXPECT_EQ(counts.lights, 2u);
    EXPECT_EQ(counts.materials, 4u);
    EXPECT_EQ(counts.textures, 2u);
    EXPECT_EQ(counts.bounded(), 6u);
}

}  // namespace
}  // namespace rayfarm::scene
