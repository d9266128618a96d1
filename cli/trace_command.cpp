// rayfarm trace: one camera sample's ray tree, for the user looking at a pixel that is a NaN,
// a firefly or acne. The tracing is the renderer's own (render::TracePixel); this file reads
// the flags and prints the tree, as text or JSON.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/render_setting_flags.h"
#include "cli/scene_flags.h"
#include "cli/scene_input.h"
#include "common/render/pixel_trace.h"
#include "common/scene/load_scene.h"

namespace rayfarm::cli {
namespace {

struct TraceFlags {
    SceneFlags scene;   // its format flag is --scene-format: --format is the output's
    std::string pixel;  // X,Y
    int sample = 0;
    std::string format = "text";
    RenderSettingFlags settings;
};

bool Finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string Text(const Vec3& v) {
    char text[96];
    std::snprintf(text, sizeof text, "(%.6g, %.6g, %.6g)", double(v.x), double(v.y), double(v.z));
    return text;
}

// A render-space point in the scene's own coordinates (world.h: render space has the eye at
// the origin), as the user wrote the scene.
Vec3 InWorld(const render::World& world, const Vec3& p) {
    return Vec3(Vec3d(p) + world.renderFromWorldOffset);
}

const char* ShapeKindName(render::Geometry::ShapeKind kind) {
    switch (kind) {
        case render::Geometry::ShapeKind::kSphere:
            return "sphere";
        case render::Geometry::ShapeKind::kTriangle:
            return "triangle";
        case render::Geometry::ShapeKind::kCone:
            return "cone";
        case render::Geometry::ShapeKind::kPlane:
            return "plane";
    }
    return "?";
}

std::string ShapeText(const render::World& world, uint32_t primitive) {
    const render::Geometry::ShapeName shape = world.geometry.ShapeOf(primitive);
    std::string text = std::string(ShapeKindName(shape.kind)) + " " + std::to_string(shape.index);
    if (shape.kind == render::Geometry::ShapeKind::kTriangle) {
        text += " of mesh " + std::to_string(shape.mesh);
    }
    return text;
}

constexpr const char* kNonFiniteFlag = "   <-- NaN or Inf";

void PrintRay(const render::World& world, const render::PixelTrace& trace, size_t index,
              int indent) {
    const render::TracedRay& ray = trace.tree.rays()[index];
    const std::string pad(size_t(indent) * 2, ' ');
    const bool shadow =
        ray.kind == render::RayKind::kShadow || ray.kind == render::RayKind::kLightSample;
    std::printf("%s#%zu %s, depth %d, from %s along %s%s\n", pad.c_str(), index,
                render::RayKindName(ray.kind), ray.depth, Text(InWorld(world, ray.origin)).c_str(),
                Text(ray.direction).c_str(), ray.NonFinite() ? kNonFiniteFlag : "");
    if (shadow) {
        std::printf("%s   to light %u at %.6g: lets through %s, adds %s\n", pad.c_str(), ray.light,
                    double(ray.distance), Text(ray.transmittance).c_str(),
                    Text(ray.contribution).c_str());
    } else {
        if (ray.hit) {
            std::printf("%s   hits %s, material %u, t %.6g, at %s, normal %s\n", pad.c_str(),
                        ShapeText(world, ray.surface.primitive).c_str(), ray.surface.material,
                        double(ray.surface.t), Text(InWorld(world, ray.surface.position)).c_str(),
                        Text(ray.surface.shadingNormal).c_str());
            std::printf("%s   surface colour %s\n", pad.c_str(), Text(ray.local).c_str());
        } else {
            std::printf("%s   misses: the background\n", pad.c_str());
        }
        std::printf("%s   weight %s, brings %s, adds %s\n", pad.c_str(), Text(ray.weight).c_str(),
                    Text(ray.radiance).c_str(), Text(ray.contribution).c_str());
    }
    const std::vector<render::TracedRay>& rays = trace.tree.rays();
    for (size_t child = index + 1; child < rays.size(); ++child) {
        if (rays[child].parent == int(index)) PrintRay(world, trace, child, indent + 1);
    }
}

void PrintText(const render::World& world, const render::RenderSettings& settings,
               const render::PixelTrace& trace) {
    const int n = settings.samplesPerAxis;
    std::printf("pixel %d,%d, sample %d of %d (cell %d,%d of its %dx%d grid), seed %llu\n",
                trace.px, trace.py, trace.sample, trace.samplesPerPixel, trace.sample % n,
                trace.sample / n, n, n, static_cast<unsigned long long>(settings.seed));
    if (trace.tree.rays().empty()) std::printf("no rays: --max-depth 0 renders black\n");
    size_t nonFinite = 0;
    for (size_t i = 0; i < trace.tree.rays().size(); ++i) {
        nonFinite += trace.tree.rays()[i].NonFinite() ? 1 : 0;
        if (trace.tree.rays()[i].parent < 0) PrintRay(world, trace, i, 0);
    }
    std::printf("sample colour %s%s\n", Text(trace.tracedColor).c_str(),
                Finite(trace.tracedColor) ? "" : " (NaN or Inf: the image takes it as black)");
    std::printf("pixel value %s (the filter over its and its neighbours' samples)\n",
                Text(trace.pixel).c_str());
    if (nonFinite > 0) std::printf("%zu rays carry NaN or Inf (marked above)\n", nonFinite);
}

nlohmann::json Json(const Vec3& v) {
    // nlohmann writes NaN and Inf as null; "non_finite" says which rays hold one.
    return nlohmann::json::array({v.x, v.y, v.z});
}

nlohmann::json JsonOf(const render::World& world, const render::RenderSettings& settings,
                      const render::PixelTrace& trace) {
    nlohmann::json out;
    out["pixel"] = {trace.px, trace.py};
    out["sample"] = trace.sample;
    out["samples_per_pixel"] = trace.samplesPerPixel;
    out["seed"] = settings.seed;
    out["settings"] = settings.Describe();
    out["rays"] = nlohmann::json::array();
    for (const render::TracedRay& ray : trace.tree.rays()) {
        nlohmann::json r;
        r["kind"] = render::RayKindName(ray.kind);
        r["depth"] = ray.depth;
        r["parent"] = ray.parent;
        r["origin"] = Json(InWorld(world, ray.origin));
        r["direction"] = Json(ray.direction);
        r["weight"] = Json(ray.weight);
        r["contribution"] = Json(ray.contribution);
        r["non_finite"] = ray.NonFinite();
        if (ray.kind == render::RayKind::kShadow || ray.kind == render::RayKind::kLightSample) {
            r["light"] = ray.light;
            r["distance"] = ray.distance;
            r["transmittance"] = Json(ray.transmittance);
        } else {
            r["radiance"] = Json(ray.radiance);
            if (ray.hit) {
                const render::Geometry::ShapeName shape =
                    world.geometry.ShapeOf(ray.surface.primitive);
                nlohmann::json hit;
                hit["shape"] = ShapeKindName(shape.kind);
                hit["index"] = shape.index;
                if (shape.kind == render::Geometry::ShapeKind::kTriangle) hit["mesh"] = shape.mesh;
                hit["primitive"] = ray.surface.primitive;
                hit["material"] = ray.surface.material;
                hit["t"] = ray.surface.t;
                hit["position"] = Json(InWorld(world, ray.surface.position));
                hit["normal"] = Json(ray.surface.shadingNormal);
                hit["surface_colour"] = Json(ray.local);
                r["hit"] = hit;
            } else {
                r["hit"] = nullptr;
            }
        }
        out["rays"].push_back(r);
    }
    out["sample_colour"] = Json(trace.tracedColor);
    out["stored_colour"] = Json(trace.storedColor);
    out["pixel_value"] = Json(trace.pixel);
    return out;
}

int RunTrace(const TraceFlags& flags) {
    const std::optional<std::vector<int>> pixel = ParseWholeNumbers(flags.pixel, 2);
    if (!pixel)
        return Fail("--pixel " + flags.pixel + " is not X,Y (two whole numbers)", kExitUsage);
    if (flags.settings.crop) {
        return Fail("--crop is for render; trace names its pixel with --pixel", kExitUsage);
    }
    Expected<scene::LoadedWorld> loaded = LoadRenderWorld(flags.scene.path, flags.scene.Format());
    if (!loaded) {
        std::fprintf(stderr, "%s\n", loaded.status().message().c_str());
        return kExitInput;
    }
    const render::RenderSettings settings = MergeSettings(flags.settings, loaded->image);
    Expected<render::PixelTrace> trace =
        render::TracePixel(loaded->world, settings, (*pixel)[0], (*pixel)[1], flags.sample);
    if (!trace) return Fail(trace.status().message(), kExitUsage);
    if (flags.format == "json") {
        std::printf("%s\n", JsonOf(loaded->world, settings, *trace).dump(2).c_str());
    } else {
        PrintText(loaded->world, settings, *trace);
    }
    return kExitDone;
}

}  // namespace

void RegisterTraceCommand(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<TraceFlags>();
    CLI::App* cmd = app.add_subcommand(
        "trace",
        "Print one camera sample's ray tree at a pixel: each ray's kind, origin, direction, hit "
        "and what it adds, NaN and Inf flagged; the same rays the render traces");
    AddSceneFlags(*cmd, flags->scene, "scene file (.sdl or .nff), or a scene bundle (.rfb)",
                  "--scene-format");
    cmd->add_option("--pixel", flags->pixel, "the pixel, X,Y from the top-left corner")
        ->required()
        ->type_name("X,Y");
    cmd->add_option("--sample", flags->sample,
                    "which of the pixel's NxN camera samples, row by row from 0")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--format", flags->format, "text, or json for machines")
        ->capture_default_str()
        ->check(CLI::IsMember({"text", "json"}));
    AddRenderSettingFlags(*cmd, flags->settings);
    cmd->callback([flags, &exitCode] { exitCode = RunTrace(*flags); });
}

}  // namespace rayfarm::cli
