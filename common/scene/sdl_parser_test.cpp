#include "common/scene/sdl_parser.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace rayfarm::scene {
namespace {

using ::testing::HasSubstr;
using FileMap = std::map<std::string, std::string>;

constexpr const char* kTriangleObj =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
    "f 1/1 2/2 3/3\n";

MemoryFileSource Files() {
    return MemoryFileSource(
        {{"dir/tex.png", "not decoded by the parser"}, {"dir/models/tri.obj", kTriangleObj}});
}

// The message of a scene that must fail, parsed as dir/s.sdl.
std::string ErrorOf(const std::string& text) {
    MemoryFileSource files = Files();
    auto scene = ParseSdlText(text, "dir/s.sdl", files);
    if (scene.ok()) return "(parsed)";
    return scene.status().message();
}

TEST(SdlParser, FullSceneParsesToTheExpectedValues) {
    const char* text = R"(# every construct once
camera { eye 0 1 5  look_at 0 1 0  up 0 1 0  fov 40 }
image { width 320 height 240 samples 3 max_depth 6 light_samples 2 }
background 0.1 0.2 0.3
ambient 0.05 0.05 0.05
material glass {
    ka 0 kd 0.1 0.2 0.3 ks 1 phong 100 reflect 0.1 transparency 0.8 ior 1.5
    gloss 0.02 translucency 0.15 two_sided false
}
material floor {
    kd 1 texture "tex.png" texture_wrap clamp texture_scale 2 4 texture_offset 0.5 0.25
}
light { center 1 2 3 radius 0.5 color 1 0.5 0.25 intensity 2 }
light { center 0 9 0 }
sphere { center 0 1 0 radius 1 material glass }
plane { point 0 0 0 normal 0 2 0 material floor }
triangle { vertices 0 0 0 1 0 0 0 1 0  normals 0 0 2 0 0 1 0 0 1  uvs 0 0 1 0 0 1 }
mesh { file "models/tri.obj" scale 2 rotate 0 0 90 translate 1 0 0 material glass }
cone { base 0 0 0 base_radius 1 apex 0 2 0 apex_radius 0.5 }
)";
    MemoryFileSource files = Files();
    auto parsed = ParseSdlText(text, "dir/s.sdl", files);
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    const Scene& s = *parsed;
    EXPECT_EQ(s.sourceName, "dir/s.sdl");
    EXPECT_EQ(s.camera.eye, Vec3d(0, 1, 5));
    EXPECT_EQ(s.camera.lookAt, Vec3d(0, 1, 0));
    EXPECT_EQ(s.camera.verticalFovDegrees, 40);
    EXPECT_EQ(s.image.width, 320);
    EXPECT_EQ(s.image.height, 240);
    EXPECT_EQ(s.image.samples, 3);
    EXPECT_EQ(s.image.maxDepth, 6);
    EXPECT_EQ(s.image.lightSamples, 2);
    EXPECT_EQ(s.background, Vec3d(0.1, 0.2, 0.3));
    EXPECT_EQ(s.ambient, Vec3d(0.05, 0.05, 0.05));

    ASSERT_EQ(s.materials.size(), 3u);
    EXPECT_EQ(s.materials[0].name, "default");
    const Material& glass = s.materials[1];
    EXPECT_EQ(glass.name, "glass");
    EXPECT_EQ(glass.ka, Vec3d(0, 0, 0));
    EXPECT_EQ(glass.kd, Vec3d(0.1, 0.2, 0.3));
    EXPECT_EQ(glass.ks, Vec3d(1, 1, 1));
    EXPECT_EQ(glass.phongExponent, 100);
    EXPECT_EQ(glass.reflectivity, Vec3d(0.1, 0.1, 0.1));
    EXPECT_EQ(glass.transparency, Vec3d(0.8, 0.8, 0.8));
    EXPECT_EQ(glass.ior, 1.5);
    EXPECT_EQ(glass.gloss, 0.02);
    EXPECT_EQ(glass.translucency, 0.15);
    EXPECT_FALSE(glass.twoSided);
    EXPECT_FALSE(glass.texture.has_value());
    const Material& floor = s.materials[2];
    ASSERT_TRUE(floor.texture.has_value());
    EXPECT_EQ(floor.texture->path, "dir/tex.png");
    EXPECT_EQ(floor.texture->wrap, TextureWrap::kClamp);
    EXPECT_EQ(floor.texture->scale, Vec2d(2, 4));
    EXPECT_EQ(floor.texture->offset, Vec2d(0.5, 0.25));
    EXPECT_TRUE(floor.twoSided);

    ASSERT_EQ(s.lights.size(), 2u);
    EXPECT_EQ(s.lights[0].center, Vec3d(1, 2, 3));
    EXPECT_EQ(s.lights[0].radius, 0.5);
    EXPECT_EQ(s.lights[0].intensity, Vec3d(2, 1, 0.5));
    EXPECT_EQ(s.lights[1].radius, 0);
    EXPECT_EQ(s.lights[1].intensity, Vec3d(1, 1, 1));

    ASSERT_EQ(s.spheres.size(), 1u);
    EXPECT_EQ(s.spheres[0].radius, 1);
    EXPECT_EQ(s.spheres[0].material, 1u);

    ASSERT_EQ(s.planes.size(), 1u);
    EXPECT_EQ(s.planes[0].normal, Vec3d(0, 1, 0));
    EXPECT_EQ(s.planes[0].uAxis, Vec3d(1, 0, 0));
    EXPECT_EQ(s.planes[0].vAxis, Vec3d(0, 0, -1));  // cross(normal, u_axis)
    EXPECT_EQ(s.planes[0].material, 2u);

    ASSERT_EQ(s.meshes.size(), 2u);
    const Mesh& triangle = s.meshes[0];
    EXPECT_EQ(triangle.name, "triangle");
    EXPECT_EQ(triangle.positions[1], Vec3d(1, 0, 0));
    EXPECT_EQ(triangle.normals[0], Vec3d(0, 0, 1));
    EXPECT_EQ(triangle.uvs[2], Vec2d(0, 1));
    EXPECT_EQ(triangle.indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(triangle.material, 0u);
    const Mesh& mesh = s.meshes[1];
    EXPECT_EQ(mesh.name, "dir/models/tri.obj");
    EXPECT_EQ(mesh.material, 1u);
    // (1,0,0) scaled to (2,0,0), turned to (0,2,0), moved to (1,2,0).
    EXPECT_NEAR(mesh.positions[1].x, 1, 1e-12);
    EXPECT_NEAR(mesh.positions[1].y, 2, 1e-12);
    EXPECT_EQ(mesh.uvs[1], Vec2d(1, 1));

    ASSERT_EQ(s.cones.size(), 1u);
    EXPECT_EQ(s.cones[0].apex, Vec3d(0, 2, 0));
    EXPECT_EQ(s.cones[0].apexRadius, 0.5);
}

TEST(SdlParser, DefaultsWhenOmitted) {
    MemoryFileSource files = Files();
    auto parsed = ParseSdlText("sphere { radius 2 center 0 0 0 }", "s.sdl", files);
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    EXPECT_FALSE(parsed->image.width.has_value());
    EXPECT_EQ(parsed->camera.eye, Camera{}.eye);
    EXPECT_EQ(parsed->materials.size(), 1u);
    EXPECT_EQ(parsed->spheres[0].material, 0u);
}

TEST(SdlParser, PlaneAxes) {
    MemoryFileSource files = Files();
    auto parsed = ParseSdlText(
        "plane { point 0 0 0 normal 1 0 0 }\n"
        "plane { point 0 0 0 normal 0 0 1 u_axis 1 1 1 }\n",
        "s.sdl", files);
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    for (const Plane& p : parsed->planes) {
        EXPECT_NEAR(glm::length(p.uAxis), 1, 1e-12);
        EXPECT_NEAR(glm::dot(p.uAxis, p.normal), 0, 1e-12);
        EXPECT_NEAR(glm::length(glm::cross(p.uAxis, p.vAxis) - p.normal), 0, 1e-12);
    }
    // A wall facing x gets z as its u axis (x is too close to its normal).
    EXPECT_EQ(parsed->planes[0].uAxis, Vec3d(0, 0, 1));
    // A given u_axis keeps only its in-plane part.
    EXPECT_NEAR(parsed->planes[1].uAxis.x, std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(parsed->planes[1].uAxis.z, 0, 1e-12);
}

TEST(SdlParser, SyntaxErrorsSayWhatWasExpected) {
    EXPECT_EQ(ErrorOf("sphere center 0 0 0"),
              "dir/s.sdl:1:8: error: expected '{' after sphere, got 'center'");
    EXPECT_EQ(ErrorOf("sphere { center 0 0 }"),
              "dir/s.sdl:1:21: error: expected number 3 of 3 for 'center', got '}'");
    EXPECT_EQ(ErrorOf("sphere {\n  center 0 0 0 radius 1\n"),
              "dir/s.sdl:3:1: error: expected '}' to close the sphere opened at dir/s.sdl:1:8, "
              "got end of file");
    // A '}' missing mid-file names the open block, not the next one's first word.
    EXPECT_EQ(ErrorOf("material red { kd 1 0 0\nmaterial blue { kd 0 0 1 }"),
              "dir/s.sdl:2:1: error: 'material' begins a statement, not a parameter of material "
              "red: the material red opened at dir/s.sdl:1:14 is missing its '}'");
    EXPECT_EQ(ErrorOf("sphere { center 0 0 0 radius 1\nmaterial m { kd 1 }"),
              "dir/s.sdl:2:12: error: unexpected '{' inside a sphere: the sphere opened at "
              "dir/s.sdl:1:8 is missing its '}'");
    EXPECT_EQ(ErrorOf("sphere { 1 }"),
              "dir/s.sdl:1:10: error: expected a parameter name of sphere or '}', got '1'");
    EXPECT_EQ(ErrorOf("{"),
              "dir/s.sdl:1:1: error: expected a statement such as 'sphere' or 'material', got '{'");
    EXPECT_EQ(ErrorOf("material glass { kd 1 0.5 }"),
              "dir/s.sdl:1:27: error: expected number 3 of 3 for 'kd', got '}'");
    EXPECT_EQ(ErrorOf("image { width 10.5 }"),
              "dir/s.sdl:1:15: error: expected an integer for 'width', got '10.5'");
    EXPECT_EQ(ErrorOf("material m { two_sided yes }"),
              "dir/s.sdl:1:24: error: expected true or false for 'two_sided', got 'yes'");
    EXPECT_EQ(
        ErrorOf("mesh { file tri.obj }"),
        "dir/s.sdl:1:13: error: invalid character '.' in name 'tri.obj'; file names go in double "
        "quotes");
    EXPECT_EQ(ErrorOf("include other"),
              "dir/s.sdl:1:9: error: expected a quoted file name to include, got 'other'");
    EXPECT_EQ(ErrorOf("mesh { file 3 }"),
              "dir/s.sdl:1:13: error: expected a quoted file name for 'file', got '3'");
}

TEST(SdlParser, NonFiniteNumbersAreRejectedWhereWritten) {
    EXPECT_EQ(ErrorOf("sphere { center 0 0 0 radius nan }"),
              "dir/s.sdl:1:30: error: expected a finite number, got 'nan'");
    EXPECT_EQ(ErrorOf("sphere { center 0 inf 0 radius 1 }"),
              "dir/s.sdl:1:19: error: expected a finite number, got 'inf'");
    EXPECT_EQ(ErrorOf("sphere { center 0 0 0\n radius 1e999 }"),
              "dir/s.sdl:2:9: error: number '1e999' is out of range");
    EXPECT_EQ(ErrorOf("light { center -Inf 0 0 }"),
              "dir/s.sdl:1:16: error: expected a finite number, got '-Inf'");
}

TEST(SdlParser, UnknownNamesGetSuggestions) {
    EXPECT_EQ(ErrorOf("sphere { center 0 0 0 raduis 1 }"),
              "dir/s.sdl:1:23: error: unknown parameter 'raduis' in sphere; did you mean "
              "'radius'?");
    EXPECT_EQ(ErrorOf("sphre { }"),
              "dir/s.sdl:1:1: error: unknown keyword 'sphre'; did you mean 'sphere'?");
    EXPECT_EQ(ErrorOf("bogus"), "dir/s.sdl:1:1: error: unknown keyword 'bogus'");
    EXPECT_EQ(ErrorOf("material glass { }\nsphere { center 0 0 0 radius 1 material glas }"),
              "dir/s.sdl:2:41: error: undefined material 'glas'; did you mean 'glass'?");
    EXPECT_EQ(ErrorOf("sphere { center 0 0 0 radius 1 material steel }"),
              "dir/s.sdl:1:41: error: undefined material 'steel' (materials must be defined "
              "before use)");
    EXPECT_EQ(ErrorOf("material m { texture \"tex.png\" texture_wrap repaet }"),
              "dir/s.sdl:1:45: error: texture_wrap must be repeat or clamp, got 'repaet'; did you "
              "mean 'repeat'?");
    EXPECT_EQ(ErrorOf("material m { kdd 1 }"),
              "dir/s.sdl:1:14: error: unknown parameter 'kdd' in material m; did you mean 'kd'?");
}

TEST(SdlParser, DuplicatesAndMissingParameters) {
    EXPECT_EQ(ErrorOf("sphere { center 0 0 0 radius 1\n radius 2 }"),
              "dir/s.sdl:2:2: error: duplicate parameter 'radius' in sphere (first given at "
              "dir/s.sdl:1:23)");
    EXPECT_EQ(ErrorOf("\n  sphere { center 0 0 0 }"),
              "dir/s.sdl:2:3: error: missing parameter 'radius' in sphere");
    EXPECT_EQ(ErrorOf("light { radius 1 }"),
              "dir/s.sdl:1:1: error: missing parameter 'center' in light");
    EXPECT_EQ(ErrorOf("mesh { scale 1 }"),
              "dir/s.sdl:1:1: error: missing parameter 'file' in mesh");
    EXPECT_EQ(ErrorOf("triangle { }"),
              "dir/s.sdl:1:1: error: missing parameter 'vertices' in triangle");
    EXPECT_EQ(ErrorOf("camera { fov 30 }\ncamera { fov 40 }"),
              "dir/s.sdl:2:1: error: 'camera' given twice (first at dir/s.sdl:1:1)");
    EXPECT_EQ(ErrorOf("material a { }\nmaterial a { }"),
              "dir/s.sdl:2:10: error: material 'a' is already defined at dir/s.sdl:1:10");
    EXPECT_EQ(ErrorOf("material default { }"),
              "dir/s.sdl:1:10: error: material 'default' is built in (grey diffuse); choose "
              "another name");
    EXPECT_EQ(ErrorOf("material m { texture_scale 1 1 }"),
              "dir/s.sdl:1:14: error: texture_scale needs a texture in the material");
}

TEST(SdlParser, ImpossibleValuesPointAtTheValue) {
    EXPECT_EQ(ErrorOf("sphere { center 0 0 0 radius -1 }"),
              "dir/s.sdl:1:30: error: sphere radius must be > 0, got -1");
    EXPECT_EQ(ErrorOf("sphere { center 0 0 0 radius 0 }"),
              "dir/s.sdl:1:30: error: sphere radius must be > 0, got 0");
    EXPECT_EQ(ErrorOf("light { center 0 0 0 radius -0.5 }"),
              "dir/s.sdl:1:29: error: light radius must be >= 0, got -0.5");
    EXPECT_EQ(ErrorOf("material m { ior 0 }"), "dir/s.sdl:1:18: error: ior must be > 0, got 0");
    EXPECT_EQ(ErrorOf("image { samples 0 }"),
              "dir/s.sdl:1:17: error: samples must be in [1, 64], got 0");
    EXPECT_EQ(ErrorOf("image { samples 65 }"),
              "dir/s.sdl:1:17: error: samples must be in [1, 64], got 65");
    EXPECT_EQ(ErrorOf("image { width 0 }"),
              "dir/s.sdl:1:15: error: width must be in [1, 16384], got 0");
    EXPECT_EQ(ErrorOf("image { height 16385 }"),
              "dir/s.sdl:1:16: error: height must be in [1, 16384], got 16385");
    EXPECT_EQ(ErrorOf("camera { fov 180 }"),
              "dir/s.sdl:1:14: error: fov must be in (0, 180), got 180");
    EXPECT_EQ(ErrorOf("camera { fov 0 }"), "dir/s.sdl:1:14: error: fov must be in (0, 180), got 0");
    EXPECT_EQ(ErrorOf("plane { point 0 0 0 normal 0 0 0 }"),
              "dir/s.sdl:1:28: error: normal must not be zero-length");
    EXPECT_EQ(ErrorOf("triangle { vertices 0 0 0 1 0 0 0 1 0 normals 0 0 1 0 0 0 0 0 1 }"),
              "dir/s.sdl:1:53: error: normal 2 of the triangle must not be zero-length");
    EXPECT_EQ(ErrorOf("camera { eye 1 2 3 look_at 1 2 3 }"),
              "dir/s.sdl:1:28: error: look_at must differ from eye");
    EXPECT_EQ(ErrorOf("camera { eye 0 5 0 look_at 0 0 0 up 0 2 0 }"),
              "dir/s.sdl:1:37: error: up must not be parallel to the view direction (eye to "
              "look_at)");
    EXPECT_EQ(ErrorOf("material m { transparency 0.5 1.5 0 }"),
              "dir/s.sdl:1:31: error: transparency must be in [0, 1], got 1.5");
    EXPECT_EQ(ErrorOf("material m { gloss -0.1 }"),
              "dir/s.sdl:1:20: error: gloss must be >= 0, got -0.1");
    EXPECT_EQ(ErrorOf("material m { translucency -1 }"),
              "dir/s.sdl:1:27: error: translucency must be >= 0, got -1");
    EXPECT_EQ(ErrorOf("material m { phong -2 }"),
              "dir/s.sdl:1:20: error: phong must be >= 0, got -2");
    EXPECT_EQ(ErrorOf("material m { kd 0.5 -0.5 0.5 }"),
              "dir/s.sdl:1:21: error: kd must be >= 0, got -0.5");
    EXPECT_EQ(ErrorOf("mesh { file \"models/tri.obj\" scale 1 0 1 }"),
              "dir/s.sdl:1:38: error: mesh scale must not be 0 (it flattens the mesh)");
    EXPECT_EQ(ErrorOf("plane { point 0 0 0 normal 0 1 0 u_axis 0 -3 0 }"),
              "dir/s.sdl:1:41: error: u_axis must not be parallel to the normal");
    EXPECT_EQ(ErrorOf("cone { base 0 0 0 base_radius 1 apex 0 0 0 apex_radius 1 }"),
              "dir/s.sdl:1:38: error: cone apex must differ from its base");
}

TEST(SdlParser, MissingAssetsNameTheFileAndWhereItWasReferenced) {
    EXPECT_EQ(ErrorOf("material m {\n  texture \"missing.png\" }"),
              "dir/s.sdl:2:11: error: cannot read texture \"missing.png\": dir/missing.png: not in "
              "the scene bundle");
    EXPECT_EQ(ErrorOf("mesh { file \"gone.obj\" }"),
              "dir/s.sdl:1:13: error: cannot read mesh \"gone.obj\": dir/gone.obj: not in the "
              "scene bundle");
    EXPECT_EQ(ErrorOf("include \"nope.sdl\""),
              "dir/s.sdl:1:9: error: cannot read included file \"nope.sdl\": dir/nope.sdl: not in "
              "the scene bundle");
}

TEST(SdlParser, BrokenMeshNamesTheProblem) {
    MemoryFileSource files(FileMap{{"empty.obj", "v 0 0 0\n"}});
    auto parsed = ParseSdlText("mesh { file \"empty.obj\" }", "s.sdl", files);
    ASSERT_FALSE(parsed.ok());
    EXPECT_EQ(parsed.status().message(),
              "s.sdl:1:13: error: cannot load mesh \"empty.obj\": empty.obj: no triangles (an OBJ "
              "mesh needs 'f' lines)");
}

// Counts reads so the test can tell the texture was checked once, not per material.
class CountingSource : public MemoryFileSource {
public:
    using MemoryFileSource::MemoryFileSource;
    Expected<std::string> Read(const std::string& resolved) override {
        ++reads[resolved];
        return MemoryFileSource::Read(resolved);
    }
    std::map<std::string, int> reads;
};

TEST(SdlParser, TexturesAreReadOnceAndStoredResolved) {
    CountingSource files(FileMap{{"scenes/textures/c.png", "png"}});
    auto parsed = ParseSdlText(
        "material a { texture \"textures/c.png\" }\n"
        "material b { texture \"./textures/../textures/c.png\" }\n",
        "scenes/s.sdl", files);
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    EXPECT_EQ(parsed->materials[2].texture->path, "scenes/textures/c.png");
    EXPECT_EQ(files.reads["scenes/textures/c.png"], 1);
}

TEST(SdlParser, IncludesResolveRelativeToTheIncludingFile) {
    MemoryFileSource files({
        {"top/main.sdl",
         "include \"parts/materials.sdl\"\nsphere { center 0 0 0 radius 1 "
         "material red }"},
        {"top/parts/materials.sdl", "include \"../common/colors.sdl\"\nmaterial red { kd 1 0 0 }"},
        {"top/common/colors.sdl", "background 0 0 1\nmaterial tex { texture \"t.png\" }"},
        {"top/common/t.png", "png"},
    });
    auto parsed = ParseSdlFile("top/main.sdl", files);
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    EXPECT_EQ(parsed->sourceName, "top/main.sdl");
    EXPECT_EQ(parsed->background, Vec3d(0, 0, 1));
    EXPECT_EQ(parsed->materials[1].texture->path, "top/common/t.png");
    EXPECT_EQ(parsed->spheres[0].material, 2u);
}

TEST(SdlParser, ErrorsInIncludedFilesNameThatFile) {
    MemoryFileSource files({{"a.sdl", "include \"b.sdl\""}, {"b.sdl", "\n\nsphere { }"}});
    auto parsed = ParseSdlFile("a.sdl", files);
    ASSERT_FALSE(parsed.ok());
    EXPECT_EQ(parsed.status().message(), "b.sdl:3:1: error: missing parameter 'center' in sphere");
}

TEST(SdlParser, IncludeCycleIsAnError) {
    MemoryFileSource files(
        {{"s/a.sdl", "include \"b.sdl\""}, {"s/b.sdl", "\ninclude \"./a.sdl\""}});
    auto parsed = ParseSdlFile("s/a.sdl", files);
    ASSERT_FALSE(parsed.ok());
    EXPECT_EQ(parsed.status().message(),
              "s/b.sdl:2:9: error: include cycle: s/a.sdl -> s/b.sdl -> s/a.sdl");
    MemoryFileSource self(FileMap{{"x.sdl", "include \"x.sdl\""}});
    auto selfParsed = ParseSdlFile("x.sdl", self);
    ASSERT_FALSE(selfParsed.ok());
    EXPECT_EQ(selfParsed.status().message(), "x.sdl:1:9: error: include cycle: x.sdl -> x.sdl");
}

TEST(SdlParser, IncludeDepthIsLimited) {
    std::map<std::string, std::string> chain;
    for (int i = 0; i < 40; ++i) {
        chain["f" + std::to_string(i) + ".sdl"] = "include \"f" + std::to_string(i + 1) + ".sdl\"";
    }
    chain["f40.sdl"] = "";
    MemoryFileSource files(chain);
    auto parsed = ParseSdlFile("f0.sdl", files);
    ASSERT_FALSE(parsed.ok());
    EXPECT_EQ(parsed.status().message(), "f31.sdl:1:1: error: includes nest deeper than 32 files");
    // 32 files deep is fine.
    chain["f31.sdl"] = "";
    MemoryFileSource shallow(chain);
    EXPECT_TRUE(ParseSdlFile("f0.sdl", shallow).ok());
}

TEST(SdlParser, UnreadableTopLevelFileGivesTheSourceMessage) {
    MemoryFileSource files(FileMap{});
    auto parsed = ParseSdlFile("absent.sdl", files);
    ASSERT_FALSE(parsed.ok());
    EXPECT_EQ(parsed.status().message(), "absent.sdl: not in the scene bundle");
}

TEST(SdlParser, ReadsFromDisk) {
    DiskFileSource files;
    auto parsed = ParseSdlFile(
        std::string(RAYFARM_SOURCE_DIR) + "/common/scene/testdata/include_main.sdl", files);
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    EXPECT_EQ(parsed->spheres.size(), 1u);
    EXPECT_EQ(parsed->meshes.size(), 1u);
    // The scene's assets, in the order first read, for bundling.
    ASSERT_EQ(files.filesRead().size(), 3u);
    EXPECT_THAT(files.filesRead()[1], HasSubstr("testdata/sub/materials.sdl"));
    EXPECT_THAT(files.filesRead()[2], HasSubstr("testdata/sub/quad.obj"));
}

}  // namespace
}  // namespace rayfarm::scene
