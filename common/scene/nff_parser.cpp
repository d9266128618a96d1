#include "common/scene/nff_parser.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "common/scene/file_loc.h"
#include "common/scene/nff_polygon.h"
#include "common/scene/nff_tokenizer.h"
#include "common/settings/setting_table.h"

// How NFF (NFF.TXT and the README of Eric Haines' SPD 3.14) maps onto a Scene:
//
//   v from F at A up U angle D hither H resolution W H
//       camera eye = F, lookAt = A, up = U (checked non-zero and not parallel to A - F; the
//       renderer orthonormalises it). NFF's angle spans the image "from the centre of the top
//       pixel row to the bottom row and left column to right column" with aspect 1, and SPD
//       shoots its 513x513 eye rays through pixel corners: the outermost rays, i.e. the image
//       edges, span the angle. SPD's own POV-Ray export agrees (|up| = 2 tan(angle / 2)), so
//       the angle is the edge-to-edge field of view. It is horizontal and vertical for the
//       square images NFF assumes; for a non-square resolution we take it as horizontal and
//       derive the vertical one. hither (and yon, which some writers add) are ignored: the
//       tracer has no near plane. image.width/height = resolution.
//   b R G B           background.
//   l X Y Z [R G B]   point light; colour defaults to white. NFF has no intensity: the SPD
//                     README suggests sqrt(n) / (2 n) for each of n lights and for the ambient
//                     term, so Ip = colour * sqrt(n) / (2 n) and Scene::ambient = the same grey
//                     (0.5 when there is no light).
//   f R G B Kd Ks Shine T ior
//       material "f<i>" (i counts `f` directives from 0): kd = ka = colour * Kd (the README asks
//       for an ambient component on every object; NFF gives no Ka, so the object colour is
//       used), ks = reflect = Ks (NFF's Ks weighs both the highlight and the mirror ray),
//       phong = Shine, transparency = T, ior = ior where T > 0 (SPD writes 0 or 1 on opaque
//       surfaces: those become 1). Always two-sided: the teapot must be, and since every SPD
//       primitive is closed or seen from one side, shading back faces changes nothing else.
//   c BX BY BZ BR AX AY AZ AR   open cone (cylinder when BR == AR).
//   s X Y Z R                   sphere.
//   p N V1 .. VN                polygon, ear-clipped into triangles.
//   pp N V1 N1 .. VN NN         polygonal patch: triangles with per-vertex normals.
//   # ...                       comment to the end of the line.
//
// Triangles go into one Mesh per run of primitives under the same `f` (one for polygons, one
// for patches), so tetra's 4,096 triangles are one mesh. image.maxDepth = 5, the SPD test
// rule (the eye ray is depth 1). NFF is left-handed (SPD README) but SPD's POV-Ray export
// keeps coordinates and puts screen-right along view x up, as render::Camera does, so
// coordinates are taken unchanged and images match SPD's.

namespace rayfarm::scene {
namespace {

constexpr int kSpdMaxDepth = 5;

enum class Range { kAny, kNonNegative, kPositive, kUnit };

bool InRange(double value, Range range) {
    switch (range) {
        case Range::kAny:
            return true;
        case Range::kNonNegative:
            return value >= 0;
        case Range::kPositive:
            return value > 0;
        case Range::kUnit:
            return value >= 0 && value <= 1;
    }
    return false;
}

const char* RangeText(Range range) {
    switch (range) {
        case Range::kAny:
            return "a number";
        case Range::kNonNegative:
            return "a number >= 0";
        case Range::kPositive:
            return "a number > 0";
        case Range::kUnit:
            return "a number in [0, 1]";
    }
    return "a number";
}

bool IsNumber(std::string_view text) {
    double ignored = 0;
    return ParseNffNumber(text, ignored);
}

class NffParser {
public:
    NffParser(std::string_view text, const std::string& name) : tokens_(text), name_(name) {
        scene_.sourceName = name;
    }

    Expected<Scene> Parse() {
        for (;;) {
            const NffToken directive = tokens_.Next();
            if (directive.AtEnd()) break;
            entity_ = directive;
            RAYFARM_RETURN_IF_ERROR(ParseDirective(directive));
        }
        Finish();
        return std::move(scene_);
    }

private:
    Status ParseDirective(const NffToken& directive) {
        const std::string_view d = directive.text;
        if (d == "v") return ParseView(directive);
        if (d == "b")
            return ReadVec3("a background colour", Range::kNonNegative, scene_.background);
        if (d == "l") return ParseLight();
        if (d == "f") return ParseFill();
        if (d == "c") return ParseCone(directive);
        if (d == "s") return ParseSphere();
        if (d == "p") return ParsePolygon(false);
        if (d == "pp") return ParsePolygon(true);
        return Unexpected(directive, "a directive (v, b, l, f, c, s, p, pp or #)");
    }

    // --- errors -------------------------------------------------------------------------

    Status Fail(const NffToken& at, std::string_view message) const {
        return ErrorAt(FileLoc{name_, at.line, at.column}, message);
    }

    // `expected <what>, got '<token>'`, the SDL parser's wording. An entity cut short (the
    // next directive, or the end of the file, where a number should be) is reported at its
    // own line, saying what it lacks: the next line is not where the mistake is.
    Status Unexpected(const NffToken& got, std::string_view what) const {
        if (got.line > entity_.line && (got.AtEnd() || IsDirective(got.text))) {
            std::string message = "this '" + std::string(entity_.text) + "' lacks ";
            message += what;
            message += got.AtEnd()
                           ? ": the file ends first"
                           : ": the next entity, '" + std::string(got.text) + "', begins at " +
                                 std::to_string(got.line) + ":" + std::to_string(got.column);
            return Fail(entity_, message);
        }
        std::string message = "expected ";
        message += what;
        message += ", got ";
        if (got.AtEnd()) {
            message += "end of file";
        } else {
            constexpr size_t kShown = 40;  // a binary file would otherwise flood the terminal
            message += '\'';
            message += got.text.substr(0, kShown);
            if (got.text.size() > kShown) message += "...";
            message += '\'';
        }
        return Fail(got, message);
    }

    static bool IsDirective(std::string_view word) {
        return word == "v" || word == "b" || word == "l" || word == "f" || word == "c" ||
               word == "s" || word == "p" || word == "pp";
    }

    // --- values -------------------------------------------------------------------------

    Status ReadNumber(std::string_view what, Range range, double& value,
                      NffToken* where = nullptr) {
        const NffToken token = tokens_.Next();
        if (where) *where = token;
        double parsed = 0;
        if (!ParseNffNumber(token.text, parsed) || !InRange(parsed, range)) {
            return Unexpected(token, std::string(what) + " (" + RangeText(range) + ")");
        }
        value = parsed;
        return Status::Ok();
    }

    Status ReadVec3(std::string_view what, Range range, Vec3d& value) {
        for (int axis = 0; axis < 3; ++axis) {
            RAYFARM_RETURN_IF_ERROR(ReadNumber(what, range, value[axis]));
        }
        return Status::Ok();
    }

    Status ReadCount(std::string_view what, int minimum, int& value, NffToken* where = nullptr) {
        const NffToken token = tokens_.Next();
        if (where) *where = token;
        int parsed = 0;
        if (!ParseNffCount(token.text, parsed) || parsed < minimum) {
            return Unexpected(
                token, std::string(what) + " (an integer >= " + std::to_string(minimum) + ")");
        }
        value = parsed;
        return Status::Ok();
    }

    // A side of the image within the limits the command line and the farm hold it to.
    Status ReadImageSide(std::string_view what, const settings::Setting<int>& setting, int& value) {
        NffToken token;
        RAYFARM_RETURN_IF_ERROR(ReadCount(what, setting.min, value, &token));
        if (value > setting.max) {
            return Unexpected(
                token, std::string(what) + " (an integer <= " + std::to_string(setting.max) + ")");
        }
        return Status::Ok();
    }

    // --- directives ---------------------------------------------------------------------

    // The lines of one viewpoint 'v', each given at most once, with where they were.
    struct ViewLines {
        std::optional<NffToken> from, at, up, angle, hither, yon, resolution;
        double angleDegrees = 0;
        int width = 0, height = 0;
    };

    Status ParseView(const NffToken& directive) {
        if (haveView_) return Fail(directive, "a second viewpoint 'v'; NFF allows one");
        haveView_ = true;
        ViewLines view;
        while (std::optional<NffToken>* slot = ViewSlot(view, tokens_.Peek().text)) {
            RAYFARM_RETURN_IF_ERROR(ReadViewLine(view, *slot));
        }
        RAYFARM_RETURN_IF_ERROR(CheckViewComplete(directive, view));
        RAYFARM_RETURN_IF_ERROR(CheckViewFrame(view));
        SetCameraAndImage(view);
        return Status::Ok();
    }

    // Where a viewpoint line starting with `keyword` goes; null when it is not one.
    static std::optional<NffToken>* ViewSlot(ViewLines& view, std::string_view keyword) {
        return keyword == "from"         ? &view.from
               : keyword == "at"         ? &view.at
               : keyword == "up"         ? &view.up
               : keyword == "angle"      ? &view.angle
               : keyword == "hither"     ? &view.hither
               : keyword == "yon"        ? &view.yon
               : keyword == "resolution" ? &view.resolution
                                         : nullptr;
    }

    Status ReadViewLine(ViewLines& view, std::optional<NffToken>& slot) {
        const NffToken token = tokens_.Next();
        if (slot.has_value()) {
            return Fail(token, "'" + std::string(token.text) + "' given twice in one viewpoint");
        }
        slot = token;
        Camera& camera = scene_.camera;
        double ignored = 0;
        if (&slot == &view.from) {
            return ReadVec3("a 'from' coordinate", Range::kAny, camera.eye);
        } else if (&slot == &view.at) {
            return ReadVec3("an 'at' coordinate", Range::kAny, camera.lookAt);
        } else if (&slot == &view.up) {
            return ReadVec3("an 'up' coordinate", Range::kAny, camera.up);
        } else if (&slot == &view.angle) {
            NffToken value;
            RAYFARM_RETURN_IF_ERROR(
                ReadNumber("a view angle in degrees", Range::kPositive, view.angleDegrees, &value));
            if (view.angleDegrees >= 180) {
                return Unexpected(value, "a view angle in degrees (in (0, 180))");
            }
            return Status::Ok();
        } else if (&slot == &view.hither || &slot == &view.yon) {
            return ReadNumber("a clipping distance", Range::kAny, ignored);
        }
        RAYFARM_RETURN_IF_ERROR(ReadImageSide("an image width", settings::kWidth, view.width));
        return ReadImageSide("an image height", settings::kHeight, view.height);
    }

    Status CheckViewComplete(const NffToken& directive, const ViewLines& view) {
        const std::pair<const std::optional<NffToken>*, const char*> required[] = {
            {&view.from, "from"}, {&view.at, "at"}, {&view.up, "up"}, {&view.angle, "angle"}};
        for (const auto& [slot, keyword] : required) {
            if (!slot->has_value()) {
                return Fail(directive,
                            std::string("this viewpoint 'v' lacks its '") + keyword + "' line");
            }
        }
        return Status::Ok();
    }

    // The camera needs a view direction and an up that is not along it.
    Status CheckViewFrame(const ViewLines& lines) {
        const Camera& camera = scene_.camera;
        const Vec3d view = camera.lookAt - camera.eye;
        const double viewLength = glm::length(view);
        if (!(viewLength > 0) || !std::isfinite(viewLength)) {
            return Fail(*lines.at, "'at' must differ from 'from' (the view has no direction)");
        }
        const double upLength = glm::length(camera.up);
        if (!(upLength > 0) || !std::isfinite(upLength)) {
            return Fail(*lines.up, "'up' must not be the zero vector");
        }
        // Only the sine of the angle between up and the view matters for the orthonormal
        // frame; 1e-9 rad is far below any intended tilt and far above rounding.
        const double sine = glm::length(glm::cross(view / viewLength, camera.up / upLength));
        if (!(sine > 1e-9)) return Fail(*lines.up, "'up' is parallel to the view direction");
        return Status::Ok();
    }

    // NFF's angle spans the image's width (SPD's images are square, where that is also its
    // height); for another resolution the vertical field of view follows from the aspect.
    void SetCameraAndImage(const ViewLines& view) {
        Camera& camera = scene_.camera;
        camera.verticalFovDegrees = view.angleDegrees;
        if (!view.resolution) return;
        scene_.image.width = view.width;
        scene_.image.height = view.height;
        if (view.width != view.height) {
            const double halfTan = std::tan(glm::radians(view.angleDegrees) * 0.5);
            camera.verticalFovDegrees =
                glm::degrees(2.0 * std::atan(halfTan * double(view.height) / double(view.width)));
        }
    }

    Status ParseLight() {
        Light light;
        RAYFARM_RETURN_IF_ERROR(ReadVec3("a light position", Range::kAny, light.center));
        Vec3d colour(1.0);
        if (IsNumber(tokens_.Peek().text)) {
            RAYFARM_RETURN_IF_ERROR(ReadVec3("a light colour", Range::kNonNegative, colour));
        }
        light.intensity = colour;  // scaled by the light count in Finish()
        scene_.lights.push_back(light);
        return Status::Ok();
    }

    Status ParseFill() {
        Vec3d colour;
        double kd = 0, ks = 0, shine = 0, transmission = 0, ior = 0;
        NffToken iorToken;
        RAYFARM_RETURN_IF_ERROR(ReadVec3("a fill colour", Range::kNonNegative, colour));
        RAYFARM_RETURN_IF_ERROR(ReadNumber("a diffuse weight Kd", Range::kNonNegative, kd));
        RAYFARM_RETURN_IF_ERROR(ReadNumber("a specular weight Ks", Range::kNonNegative, ks));
        RAYFARM_RETURN_IF_ERROR(ReadNumber("a Phong exponent", Range::kNonNegative, shine));
        RAYFARM_RETURN_IF_ERROR(ReadNumber("a transmittance T", Range::kUnit, transmission));
        RAYFARM_RETURN_IF_ERROR(ReadNumber("an index of refraction", Range::kAny, ior, &iorToken));
        if (transmission > 0 && !(ior > 0)) {
            return Unexpected(iorToken, "an index of refraction > 0 (the surface has T > 0)");
        }

        Material material;
        material.name = "f" + std::to_string(fillCount_++);
        material.kd = colour * kd;
        material.ka = material.kd;
        material.ks = Vec3d(ks);
        material.reflectivity = Vec3d(ks);
        material.phongExponent = shine;
        material.transparency = Vec3d(transmission);
        material.ior = transmission > 0 ? ior : (ior > 0 ? ior : 1.0);
        material.twoSided = true;
        currentMaterial_ = uint32_t(scene_.materials.size());
        scene_.materials.push_back(std::move(material));
        flatMesh_.reset();
        smoothMesh_.reset();
        return Status::Ok();
    }

    Status ParseCone(const NffToken& directive) {
        Cone cone;
        RAYFARM_RETURN_IF_ERROR(ReadVec3("a cone base point", Range::kAny, cone.base));
        RAYFARM_RETURN_IF_ERROR(
            ReadNumber("a cone base radius", Range::kNonNegative, cone.baseRadius));
        RAYFARM_RETURN_IF_ERROR(ReadVec3("a cone apex point", Range::kAny, cone.apex));
        RAYFARM_RETURN_IF_ERROR(
            ReadNumber("a cone apex radius", Range::kNonNegative, cone.apexRadius));
        if (!(glm::length(cone.apex - cone.base) > 0)) {
            return Fail(directive, "cone base and apex are the same point");
        }
        if (!(std::max(cone.baseRadius, cone.apexRadius) > 0)) {
            return Fail(directive, "cone has two zero radii");
        }
        cone.material = CurrentMaterial();
        scene_.cones.push_back(cone);
        return Status::Ok();
    }

    Status ParseSphere() {
        Sphere sphere;
        RAYFARM_RETURN_IF_ERROR(ReadVec3("a sphere centre", Range::kAny, sphere.center));
        RAYFARM_RETURN_IF_ERROR(ReadNumber("a sphere radius", Range::kPositive, sphere.radius));
        sphere.material = CurrentMaterial();
        scene_.spheres.push_back(sphere);
        return Status::Ok();
    }

    Status ParsePolygon(bool patch) {
        int count = 0;
        RAYFARM_RETURN_IF_ERROR(
            ReadCount(patch ? "a patch vertex count" : "a polygon vertex count", 3, count));
        positions_.clear();
        normals_.clear();
        for (int i = 0; i < count; ++i) {
            Vec3d p, n;
            RAYFARM_RETURN_IF_ERROR(ReadVec3("a vertex coordinate", Range::kAny, p));
            positions_.push_back(p);
            if (patch) {
                RAYFARM_RETURN_IF_ERROR(ReadVec3("a vertex normal coordinate", Range::kAny, n));
                normals_.push_back(n);
            }
        }
        AddPolygon(patch);
        return Status::Ok();
    }

    // --- building -----------------------------------------------------------------------

    uint32_t CurrentMaterial() {
        if (!currentMaterial_) {
            // Geometry before any `f`: NFF does not define it, so give it a plain material.
            Material material;
            material.name = "nff_default";
            material.ka = material.kd;
            material.twoSided = true;
            currentMaterial_ = uint32_t(scene_.materials.size());
            scene_.materials.push_back(std::move(material));
        }
        return *currentMaterial_;
    }

    Mesh& CurrentMesh(bool smooth) {
        std::optional<size_t>& index = smooth ? smoothMesh_ : flatMesh_;
        if (!index) {
            Mesh mesh;
            mesh.material = CurrentMaterial();
            mesh.name = name_ + " " + scene_.materials[mesh.material].name +
                        (smooth ? " patches" : " polygons");
            index = scene_.meshes.size();
            scene_.meshes.push_back(std::move(mesh));
        }
        return scene_.meshes[*index];
    }

    // Triangulates positions_ (and normals_ for a patch) into the current run's mesh; a
    // polygon without area adds nothing (not even the run's mesh).
    void AddPolygon(bool smooth) {
        if (polygon_.Triangulate(positions_, normals_, smooth) == 0) return;
        polygon_.AppendTo(CurrentMesh(smooth));
    }

    void Finish() {
        const double n = double(std::max<size_t>(scene_.lights.size(), 1));
        const double share = std::sqrt(n) / (2.0 * n);
        for (Light& light : scene_.lights) light.intensity *= share;
        scene_.ambient = Vec3d(share);
        scene_.image.maxDepth = kSpdMaxDepth;
    }

    NffTokenizer tokens_;
    std::string name_;
    Scene scene_;
    bool haveView_ = false;
    NffToken entity_;  // the directive being parsed, where an entity cut short is reported
    int fillCount_ = 0;
    std::optional<uint32_t> currentMaterial_;
    std::optional<size_t> flatMesh_, smoothMesh_;  // of the current `f` run
    // Scratch reused across polygons, so a 10,000-polygon file allocates a handful of times.
    std::vector<Vec3d> positions_, normals_;
    NffPolygon polygon_;
};

}  // namespace

Expected<Scene> ParseNffText(const std::string& text, const std::string& name) {
    return NffParser(text, name).Parse();
}

Expected<Scene> ParseNffFile(const std::string& path, FileSource& files) {
    const std::string resolved = files.Resolve("", path);
    Expected<std::string> text = files.Read(resolved);
    if (!text.ok()) return text.status();
    return ParseNffText(*text, resolved);
}

}  // namespace rayfarm::scene
