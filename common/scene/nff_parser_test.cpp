#include "common/scene/nff_parser.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/scene/nff_tokenizer.h"

namespace rayfarm::scene {
namespace {

const std::string kTestData = std::string(RAYFARM_SOURCE_DIR) + "/common/scene/testdata/nff/";
const std::string kSpdData = std::string(RAYFARM_SOURCE_DIR) + "/tests/data/spd/";

Scene ParseOk(const std::string& text, const std::string& name = "t.nff") {
    Expected<Scene> scene = ParseNffText(text, name);
    EXPECT_TRUE(scene.ok()) << scene.status().message();
    return scene.ok() ? *scene : Scene{};
}

Scene ParseFileOk(const std::string& path) {
    DiskFileSource files;
    Expected<Scene> scene = ParseNffFile(path, files);
    EXPECT_TRUE(scene.ok()) << scene.status().message();
    return scene.ok() ? *scene : Scene{};
}

std::string ParseError(const std::string& text) {
    Expected<Scene> scene = ParseNffText(text, "e.nff");
    EXPECT_FALSE(scene.ok()) << "parsed without error:\n" << text;
    return scene.ok() ? "" : scene.status().message();
}

size_t TriangleCount(const Scene& scene) {
    size_t count = 0;
    for (const Mesh& mesh : scene.meshes) count += mesh.indices.size() / 3;
    return count;
}

const Material& MaterialNamed(const Scene& scene, const std::string& name) {
    for (const Material& m : scene.materials) {
        if (m.name == name) return m;
    }
    ADD_FAILURE() << "no material " << name;
    static const Material kNone;
    return kNone;
}

void ExpectVec(const Vec3d& actual, const Vec3d& expected, double tolerance = 1e-12) {
    EXPECT_NEAR(actual.x, expected.x, tolerance);
    EXPECT_NEAR(actual.y, expected.y, tolerance);
    EXPECT_NEAR(actual.z, expected.z, tolerance);
}

TEST(NffParser, EveryDirectiveMapsAsDocumented) {
    const Scene scene = ParseFileOk(kTestData + "all_directives.nff");

    ExpectVec(scene.camera.eye, {0, -10, 2});
    ExpectVec(scene.camera.lookAt, {0, 0, 1});
    ExpectVec(scene.camera.up, {0, 0.3, 1});  // kept as written: the renderer orthonormalises
    // 320x240: the angle is horizontal, the vertical fov follows from the aspect ratio.
    const double expectedFov =
        2 * std::atan(std::tan(20.0 * M_PI / 180) * 240.0 / 320.0) * 180 / M_PI;
    EXPECT_NEAR(scene.camera.verticalFovDegrees, expectedFov, 1e-12);
    EXPECT_EQ(scene.image.width, 320);
    EXPECT_EQ(scene.image.height, 240);
    EXPECT_EQ(scene.image.maxDepth, 5);
    EXPECT_FALSE(scene.image.samples.has_value());
    ExpectVec(scene.background, {0.1, 0.2, 0.3});

    // Two lights: each and the ambient term get sqrt(2) / 4 (the SPD README's rule).
    const double share = std::sqrt(2.0) / 4;
    ASSERT_EQ(scene.lights.size(), 2u);
    ExpectVec(scene.lights[0].center, {5, 5, 10});
    ExpectVec(scene.lights[0].intensity, Vec3d(share));
    EXPECT_EQ(scene.lights[0].radius, 0);
    ExpectVec(scene.lights[1].intensity, Vec3d(1, 0.5, 0.25) * share);
    ExpectVec(scene.ambient, Vec3d(share));

    ASSERT_EQ(scene.materials.size(), 2u);
    const Material& f0 = scene.materials[0];
    EXPECT_EQ(f0.name, "f0");
    ExpectVec(f0.kd, {0.8, 0.4, 0.2});
    ExpectVec(f0.ka, f0.kd);
    ExpectVec(f0.ks, Vec3d(0.2));
    ExpectVec(f0.reflectivity, Vec3d(0.2));
    EXPECT_EQ(f0.phongExponent, 50);
    ExpectVec(f0.transparency, Vec3d(0));
    EXPECT_EQ(f0.ior, 1);  // NFF's 0 on an opaque surface
    EXPECT_TRUE(f0.twoSided);
    const Material& f1 = scene.materials[1];
    EXPECT_EQ(f1.name, "f1");
    ExpectVec(f1.kd, {0.09, 0.09, 0.1});
    EXPECT_EQ(f1.phongExponent, 101.148);
    ExpectVec(f1.transparency, Vec3d(0.9));
    EXPECT_EQ(f1.ior, 1.5);
    EXPECT_TRUE(f1.twoSided);

    // The first cone is on one line, the second spread over five: tokens, not lines.
    ASSERT_EQ(scene.cones.size(), 2u);
    ExpectVec(scene.cones[0].base, {0, 0, 0});
    EXPECT_EQ(scene.cones[0].baseRadius, 1);
    ExpectVec(scene.cones[0].apex, {0, 0, 2});
    EXPECT_EQ(scene.cones[0].apexRadius, 0.5);
    EXPECT_EQ(scene.cones[0].material, 0u);
    ExpectVec(scene.cones[1].base, {1, 1, 1});
    ExpectVec(scene.cones[1].apex, {1, 1, 3});
    EXPECT_EQ(scene.cones[1].baseRadius, 0.25);
    EXPECT_EQ(scene.cones[1].apexRadius, 0.25);

    ASSERT_EQ(scene.spheres.size(), 1u);
    ExpectVec(scene.spheres[0].center, {2, 0, 1});
    EXPECT_EQ(scene.spheres[0].radius, 0.75);
    EXPECT_EQ(scene.spheres[0].material, 0u);

    // Under f1: one mesh for the two polygons (2 + 4 triangles), one for the patch.
    ASSERT_EQ(scene.meshes.size(), 2u);
    EXPECT_EQ(scene.meshes[0].indices.size(), 18u);
    EXPECT_TRUE(scene.meshes[0].normals.empty());
    EXPECT_EQ(scene.meshes[0].material, 1u);
    EXPECT_EQ(scene.meshes[0].positions.size(), 10u);  // only the polygons' own vertices
    ASSERT_EQ(scene.meshes[1].indices.size(), 3u);
    ASSERT_EQ(scene.meshes[1].normals.size(), 3u);
    for (const Vec3d& n : scene.meshes[1].normals) ExpectVec(n, {0, 0, 1});  // normalised
    EXPECT_EQ(scene.meshes[1].material, 1u);
}

TEST(NffParser, ConeOnOneLineEqualsConeOnManyLines) {
    const Scene one = ParseOk("c 1 2 3 0.5 4 5 6 0.25\n");
    const Scene many = ParseOk("c\n1\n2 3\n  0.5\t4 5\n6\n0.25");
    ASSERT_EQ(one.cones.size(), 1u);
    ASSERT_EQ(many.cones.size(), 1u);
    EXPECT_EQ(one.cones[0].base, many.cones[0].base);
    EXPECT_EQ(one.cones[0].apex, many.cones[0].apex);
    EXPECT_EQ(one.cones[0].baseRadius, many.cones[0].baseRadius);
    EXPECT_EQ(one.cones[0].apexRadius, many.cones[0].apexRadius);
}

TEST(NffParser, MeshPerMaterialRun) {
    const std::string triangle = "p 3 0 0 0 1 0 0 0 1 0\n";
    const std::string patch = "pp 3 0 0 1 0 0 1 1 0 1 0 0 1 0 1 1 0 0 1\n";
    const Scene scene = ParseOk("f 1 1 1 1 0 1 0 0\n" + triangle + "s 0 0 0 1\n" + triangle +
                                patch + triangle + "f 1 0 0 1 0 1 0 0\n" + triangle + triangle);
    // Run f0: polygons (3 triangles, the sphere does not break the run) and patches apart.
    ASSERT_EQ(scene.meshes.size(), 3u);
    EXPECT_EQ(scene.meshes[0].indices.size(), 9u);
    EXPECT_EQ(scene.meshes[0].material, 0u);
    EXPECT_EQ(scene.meshes[1].indices.size(), 3u);
    EXPECT_EQ(scene.meshes[1].normals.size(), 3u);
    EXPECT_EQ(scene.meshes[2].indices.size(), 6u);
    EXPECT_EQ(scene.meshes[2].material, 1u);
}

TEST(NffParser, GeometryBeforeAnyFillGetsAPlainMaterial) {
    const Scene scene = ParseOk("s 0 0 0 1\nf 1 0 0 1 0 1 0 0\ns 1 1 1 1\n");
    ASSERT_EQ(scene.materials.size(), 2u);
    EXPECT_EQ(scene.materials[0].name, "nff_default");
    EXPECT_EQ(scene.materials[1].name, "f0");  // `f` numbering is unaffected
    EXPECT_EQ(scene.spheres[0].material, 0u);
    EXPECT_EQ(scene.spheres[1].material, 1u);
}

TEST(NffParser, NoLightsStillGivesAnAmbientTerm) {
    const Scene scene = ParseOk("s 0 0 0 1\n");
    ExpectVec(scene.ambient, Vec3d(0.5));
}

TEST(NffParser, DegenerateAndInconsistentPatchesGiveFiniteUnitNormals) {
    const Scene scene = ParseFileOk(kTestData + "degenerate_patch.nff");
    ASSERT_EQ(scene.meshes.size(), 1u);
    const Mesh& mesh = scene.meshes[0];
    EXPECT_EQ(mesh.indices.size(), 6u);  // the collinear patch adds nothing
    ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
    for (const Vec3d& n : mesh.normals) {
        // The zero normal became the geometric one; the one against the winding was flipped.
        ExpectVec(n, {0, 0, 1});
    }
}

TEST(NffParser, PatchWindingFollowsTheMajorityOfItsNormals) {
    // Clockwise seen from +z, but every normal says +z: the triangle is turned around.
    const Scene scene = ParseOk("pp 3 0 0 0 0 0 1  0 1 0 0 0 1  1 0 0 0 0 1\n");
    ASSERT_EQ(scene.meshes.size(), 1u);
    const Mesh& mesh = scene.meshes[0];
    ASSERT_EQ(mesh.indices.size(), 3u);
    const Vec3d a = mesh.positions[mesh.indices[0]];
    const Vec3d b = mesh.positions[mesh.indices[1]];
    const Vec3d c = mesh.positions[mesh.indices[2]];
    EXPECT_GT(glm::cross(b - a, c - a).z, 0);
    for (const Vec3d& n : mesh.normals) ExpectVec(n, {0, 0, 1});
}

TEST(NffParser, ConcavePolygonIsNotFanned) {
    // A "U": a fan from the first vertex would cover the notch between the arms.
    const Scene scene = ParseOk("p 8  0 0 0  3 0 0  3 3 0  2 3 0  2 1 0  1 1 0  1 3 0  0 3 0\n");
    ASSERT_EQ(scene.meshes.size(), 1u);
    const Mesh& mesh = scene.meshes[0];
    EXPECT_EQ(mesh.indices.size(), 18u);
    double area = 0;
    for (size_t t = 0; t < mesh.indices.size(); t += 3) {
        const Vec3d a = mesh.positions[mesh.indices[t]];
        const Vec3d b = mesh.positions[mesh.indices[t + 1]];
        const Vec3d c = mesh.positions[mesh.indices[t + 2]];
        const Vec3d centroid = (a + b + c) / 3.0;
        EXPECT_FALSE(centroid.x > 1 && centroid.x < 2 && centroid.y > 1) << "inside the notch";
        area += glm::cross(b - a, c - a).z / 2;
    }
    EXPECT_NEAR(area, 7, 1e-12);
}

TEST(NffParser, NumbersAsPrintfWritesThem) {
    const Scene scene = ParseOk("s +1 -2.5e-1 1e-400 .5\n");
    ASSERT_EQ(scene.spheres.size(), 1u);
    ExpectVec(scene.spheres[0].center, {1, -0.25, 0});  // an underflow reads as 0
    EXPECT_EQ(scene.spheres[0].radius, 0.5);
}

TEST(NffParser, SquareResolutionKeepsTheAngle) {
    const Scene scene = ParseOk("v from 0 0 5 at 0 0 0 up 0 1 0 angle 30 resolution 64 64\n");
    EXPECT_EQ(scene.camera.verticalFovDegrees, 30);
    // hither is optional and ignored; resolution too (then the command line decides).
    const Scene bare = ParseOk("v from 0 0 5 at 0 0 0 up 0 1 0 angle 30\n");
    EXPECT_EQ(bare.camera.verticalFovDegrees, 30);
    EXPECT_FALSE(bare.image.width.has_value());
}

TEST(NffParser, UpNeedNotBePerpendicularButMustNotBeParallel) {
    // tetra's up is at 70 degrees to its view; it is stored as written and Gram-Schmidt
    // against the view (what the renderer does) leaves a well-defined unit up.
    const Scene scene = ParseFileOk(kSpdData + "tetra-s1.nff");
    ExpectVec(scene.camera.up, {-0.816497, -0.816497, 0.816497});
    const Vec3d forward = glm::normalize(scene.camera.lookAt - scene.camera.eye);
    const Vec3d right = glm::normalize(glm::cross(forward, scene.camera.up));
    const Vec3d up = glm::cross(right, forward);
    EXPECT_NEAR(glm::length(up), 1, 1e-12);
    EXPECT_NEAR(glm::dot(up, forward), 0, 1e-12);
    EXPECT_GT(glm::dot(up, scene.camera.up), 0);

    EXPECT_EQ(ParseError("v\nfrom 0 0 0\nat 0 0 1\nup 0 0 -2\nangle 45\n"),
              "e.nff:4:1: error: 'up' is parallel to the view direction");
    EXPECT_EQ(ParseError("v\nfrom 0 0 0\nat 0 0 1\nup 0 0 0\nangle 45\n"),
              "e.nff:4:1: error: 'up' must not be the zero vector");
    EXPECT_EQ(ParseError("v\nfrom 1 2 3\nat 1 2 3\nup 0 0 1\nangle 45\n"),
              "e.nff:3:1: error: 'at' must differ from 'from' (the view has no direction)");
}

TEST(NffParser, ErrorsNameFileLineAndColumn) {
    EXPECT_EQ(ParseError("v from 0 0 5 at 0 0 0 up 0 1 0 angle 45\nq 1 2 3\n"),
              "e.nff:2:1: error: expected a directive (v, b, l, f, c, s, p, pp or #), got 'q'");
    EXPECT_EQ(ParseError("s 0 0 0 -1\n"),
              "e.nff:1:9: error: expected a sphere radius (a number > 0), got '-1'");
    EXPECT_EQ(ParseError("p 2\n0 0 0\n1 0 0\n"),
              "e.nff:1:3: error: expected a polygon vertex count (an integer >= 3), got '2'");
    EXPECT_EQ(ParseError("pp 3.5\n"),
              "e.nff:1:4: error: expected a patch vertex count (an integer >= 3), got '3.5'");
    EXPECT_EQ(ParseError("s 0 nan 0 1\n"),
              "e.nff:1:5: error: expected a sphere centre (a number), got 'nan'");
    EXPECT_EQ(ParseError("s 0 0 inf 1\n"),
              "e.nff:1:7: error: expected a sphere centre (a number), got 'inf'");
    EXPECT_EQ(ParseError("s 0 0 -1e999 1\n"),
              "e.nff:1:7: error: expected a sphere centre (a number), got '-1e999'");
    EXPECT_EQ(ParseError("s 0 0 0"),
              "e.nff:1:8: error: expected a sphere radius (a number > 0), got end of file");
    // An entity cut short is reported at its own line, with what it lacks.
    EXPECT_EQ(ParseError("p 3\n0 0 0\n1 0 0\n"),
              "e.nff:1:1: error: this 'p' lacks a vertex coordinate (a number): the file ends "
              "first");
    EXPECT_EQ(ParseError("b 0 0 0\ns 0 0 0\ns 0 0 0 1\n"),
              "e.nff:2:1: error: this 's' lacks a sphere radius (a number > 0): the next entity, "
              "'s', begins at 3:1");
    EXPECT_EQ(ParseError("c 0 0 0 -1 0 0 1 1\n"),
              "e.nff:1:9: error: expected a cone base radius (a number >= 0), got '-1'");
    EXPECT_EQ(ParseError("c 0 0 0 0 0 0 1 0\n"), "e.nff:1:1: error: cone has two zero radii");
    EXPECT_EQ(ParseError("  c 1 1 1 1 1 1 1 1\n"),
              "e.nff:1:3: error: cone base and apex are the same point");
    EXPECT_EQ(ParseError("f 1 1 1 0.5 0.5 10 1.5 1\n"),
              "e.nff:1:20: error: expected a transmittance T (a number in [0, 1]), got '1.5'");
    EXPECT_EQ(ParseError("f 1 1 1 0.5 0.5 10 0.5 0\n"),
              "e.nff:1:24: error: expected an index of refraction > 0 (the surface has T > 0), "
              "got '0'");
    EXPECT_EQ(ParseError("f 1 -1 1 0.5 0.5 10 0 0\n"),
              "e.nff:1:5: error: expected a fill colour (a number >= 0), got '-1'");
    EXPECT_EQ(ParseError("l 1 2 3 1 1\ns 0 0 0 1\n"),
              "e.nff:1:1: error: this 'l' lacks a light colour (a number >= 0): the next entity, "
              "'s', begins at 2:1");
    EXPECT_EQ(ParseError("v from 0 0 5 at 0 0 0 up 0 1 0 angle 180\n"),
              "e.nff:1:38: error: expected a view angle in degrees (in (0, 180)), got '180'");
    EXPECT_EQ(ParseError("v from 0 0 5 at 0 0 0 up 0 1 0 angle 45 resolution 0 512\n"),
              "e.nff:1:52: error: expected an image width (an integer >= 1), got '0'");
    // The command line's and the farm's limit (common/settings/setting_table.h).
    EXPECT_EQ(ParseError("v from 0 0 5 at 0 0 0 up 0 1 0 angle 45 resolution 512 16385\n"),
              "e.nff:1:56: error: expected an image height (an integer <= 16384), got '16385'");
    EXPECT_EQ(ParseError("v from 0 0 5 at 0 0 0 up 0 1 0\ns 0 0 0 1\n"),
              "e.nff:1:1: error: this viewpoint 'v' lacks its 'angle' line");
    EXPECT_EQ(ParseError("v from 0 0 5 from 0 0 5\n"),
              "e.nff:1:14: error: 'from' given twice in one viewpoint");
    const std::string view = "v from 0 0 5 at 0 0 0 up 0 1 0 angle 45\n";
    EXPECT_EQ(ParseError(view + view), "e.nff:2:1: error: a second viewpoint 'v'; NFF allows one");
    // A long bad token is shortened in the message.
    EXPECT_EQ(ParseError(std::string(60, 'x')),
              "e.nff:1:1: error: expected a directive (v, b, l, f, c, s, p, pp or #), got '" +
                  std::string(40, 'x') + "...'");
}

TEST(NffParser, FileSourceErrorsPassThrough) {
    MemoryFileSource files(std::map<std::string, std::string>{{"scene.nff", "s 0 0 0 1\n"}});
    Expected<Scene> scene = ParseNffFile("scene.nff", files);
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    EXPECT_EQ(scene->sourceName, "scene.nff");
    EXPECT_EQ(scene->spheres.size(), 1u);
    Expected<Scene> missing = ParseNffFile("other.nff", files);
    ASSERT_FALSE(missing.ok());
    EXPECT_THAT(missing.status().message(), ::testing::HasSubstr("other.nff"));
}

struct SpdCounts {
    const char* file;
    size_t spheres, triangles, cones, lights, materials, meshes;
};

TEST(NffParser, SpdSizeOneScenes) {
    // Triangles: a quad is 2; teapot's 56 patches include 4 without area (the spout tip at
    // this coarse size), which are dropped: 52 + 2 for its checkerboard square.
    const SpdCounts expected[] = {
        {"balls-s1.nff", 10, 2, 0, 3, 2, 1},
        {"mount-s1.nff", 4, 8, 0, 1, 2, 1},
        {"teapot-s1.nff", 0, 54, 0, 2, 3, 2},
        {"tetra-s1.nff", 0, 4, 0, 1, 1, 1},
    };
    for (const SpdCounts& e : expected) {
        SCOPED_TRACE(e.file);
        const Scene scene = ParseFileOk(kSpdData + e.file);
        EXPECT_EQ(scene.spheres.size(), e.spheres);
        EXPECT_EQ(TriangleCount(scene), e.triangles);
        EXPECT_EQ(scene.cones.size(), e.cones);
        EXPECT_EQ(scene.lights.size(), e.lights);
        EXPECT_EQ(scene.materials.size(), e.materials);
        EXPECT_EQ(scene.meshes.size(), e.meshes);
        EXPECT_EQ(scene.image.width, 512);
        EXPECT_EQ(scene.image.height, 512);
        EXPECT_EQ(scene.image.maxDepth, 5);
        EXPECT_EQ(scene.camera.verticalFovDegrees, 45);
        ExpectVec(scene.background, {0.078, 0.361, 0.753});
        const double n = double(e.lights);
        for (const Light& light : scene.lights) {
            ExpectVec(light.intensity, Vec3d(std::sqrt(n) / (2 * n)));
        }
        for (const Mesh& mesh : scene.meshes) {
            for (const Vec3d& normal : mesh.normals) {
                EXPECT_TRUE(std::isfinite(normal.x + normal.y + normal.z));
                EXPECT_NEAR(glm::length(normal), 1, 1e-12);
            }
            for (uint32_t index : mesh.indices) ASSERT_LT(index, mesh.positions.size());
        }
    }
    // mount's glass: T 0.9 with ior 1.5, Ks as both highlight and mirror weight.
    const Scene mount = ParseFileOk(kSpdData + "mount-s1.nff");
    const Material& glass = MaterialNamed(mount, "f0");
    ExpectVec(glass.transparency, Vec3d(0.9));
    EXPECT_EQ(glass.ior, 1.5);
    ExpectVec(glass.ks, Vec3d(0.1));
    ExpectVec(glass.reflectivity, Vec3d(0.1));
    ExpectVec(glass.kd, Vec3d(0.1));
}

TEST(NffTokenizer, LocationsSkipCommentsAndCountTabsAsOneColumn) {
    NffTokenizer tokens("# header\n\tv  from # rest\n#\n  1.5");
    NffToken t = tokens.Next();
    EXPECT_EQ(t.text, "v");
    EXPECT_EQ(t.line, 2);
    EXPECT_EQ(t.column, 2);
    EXPECT_EQ(tokens.Peek().text, "from");
    t = tokens.Next();
    EXPECT_EQ(t.column, 5);
    t = tokens.Next();
    EXPECT_EQ(t.text, "1.5");
    EXPECT_EQ(t.line, 4);
    EXPECT_EQ(t.column, 3);
    EXPECT_TRUE(tokens.Next().AtEnd());
}

TEST(NffTokenizer, NumbersAndCounts) {
    double value = 0;
    EXPECT_TRUE(ParseNffNumber("1.11022e-16", value));
    EXPECT_EQ(value, 1.11022e-16);
    EXPECT_TRUE(ParseNffNumber("-0", value));
    EXPECT_TRUE(std::signbit(value));
    EXPECT_TRUE(ParseNffNumber("-1e-999", value));
    EXPECT_EQ(value, 0);
    EXPECT_TRUE(ParseNffNumber("0.0000001e-320", value));
    EXPECT_EQ(value, 0);
    for (const char* bad : {"", "-", "+", "1e999", "9e99999999999999999999", "nan", "-inf",
                            "infinity", "1.0.0", "1,5", "0x10", "e5", "--1", "3a"}) {
        EXPECT_FALSE(ParseNffNumber(bad, value)) << bad;
    }
    int count = 0;
    EXPECT_TRUE(ParseNffCount("144", count));
    EXPECT_EQ(count, 144);
    for (const char* bad : {"", "-3", "3.0", "1e2", "99999999999", "x"}) {
        EXPECT_FALSE(ParseNffCount(bad, count)) << bad;
    }
}

}  // namespace
}  // namespace rayfarm::scene
