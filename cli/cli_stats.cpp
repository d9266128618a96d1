#include "cli/cli_stats.h"

#include <cstdio>
#include <sstream>

namespace rayfarm::cli {
namespace {

double MraysPerSecond(const RenderReport& r) {
    return r.seconds > 0 ? double(r.rays.total()) / r.seconds * 1e-6 : 0.0;
}

// "verify: 16 tiles checked, 1 mismatch, worker w2 blocked, 9 tiles re-rendered; the
// coordinator rendered 3 tiles itself".
std::string VerifyLine(const nlohmann::json& verify) {
    const int mismatches = verify.value("mismatches", 0);
    std::string text = "verify: " + std::to_string(verify.value("tiles_checked", 0)) +
                       " tiles checked, " + std::to_string(mismatches) +
                       (mismatches == 1 ? " mismatch" : " mismatches");
    for (const nlohmann::json& name : verify["blocked"]) {
        text += ", worker " + name.get<std::string>() + " blocked";
    }
    text += ", " + std::to_string(verify.value("tiles_rerendered", 0)) + " tiles re-rendered";
    if (const int own = verify.value("coordinator_renders", 0); own > 0) {
        text += "; the coordinator rendered " + std::to_string(own) + " tiles itself";
    }
    return text + "\n";
}

// "farm: a worker took 0.41 s to join (bundle, scene, world), then 2.1 ms a tile beyond its
// tracing": what the overhead is made of, so that a user can choose the tile size (each tile
// pays the second) and the worker count (each worker pays the first). Empty when the workers
// rendered too few tiles to tell.
std::string CostLine(const nlohmann::json& farm) {
    const double join = farm.value("join_seconds", -1.0);
    const double perTile = farm.value("overhead_seconds_per_tile", -1.0);
    if (join < 0) return "";
    char line[192];
    int n = std::snprintf(line, sizeof line,
                          "farm: a worker took %.2f s to join (bundle, scene, world)", join);
    if (perTile >= 0 && n > 0 && size_t(n) < sizeof line) {
        std::snprintf(line + n, sizeof line - size_t(n), ", then %.1f ms a tile beyond tracing",
                      perTile * 1e3);
    }
    return std::string(line) + "\n";
}

}  // namespace

nlohmann::json ToJson(const RenderReport& r) {
    nlohmann::json j;
    j["scene"] = r.scene;
    j["output"] = r.output;
    j["width"] = r.settings.width;
    j["height"] = r.settings.height;
    j["samples_per_axis"] = r.settings.samplesPerAxis;
    j["samples_per_pixel"] = r.settings.samplesPerAxis * r.settings.samplesPerAxis;
    j["settings"] = r.settings.Describe();
    j["threads"] = r.threads;
    j["tiles"] = r.tiles;
    j["seconds"] = r.seconds;
    j["setup_seconds"] = r.setupSeconds;
    j["rays"] = {{"camera", r.rays.camera},
                 {"shadow", r.rays.shadow},
                 {"reflection", r.rays.reflection},
                 {"refraction", r.rays.refraction},
                 {"total", r.rays.total()}};
    j["mrays_per_second"] = MraysPerSecond(r);
    if (r.geometry) {
        const render::GeometryStats& g = *r.geometry;
        j["geometry"] = {{"primitives", g.primitives},
                         {"planes", g.planes},
                         {"bvh_nodes", g.bvhNodes},
                         {"bvh_bytes", g.bvhBytes},
                         {"bvh_build_seconds", g.buildSeconds},
                         {"traversal_simd", g.traversalSimd},
                         {"see_through_primitives", g.seeThroughPrimitives}};
    }
    if (r.sceneCounts) {
        const scene::SceneCounts& c = *r.sceneCounts;
        j["scene_counts"] = {{"spheres", c.spheres},  {"triangles", c.triangles},
                             {"cones", c.cones},      {"planes", c.planes},
                             {"lights", c.lights},    {"materials", c.materials},
                             {"textures", c.textures}};
    }
    if (!r.farm.is_null()) j["farm"] = r.farm;
    return j;
}

std::string FormatSummary(const RenderReport& r) {
    std::ostringstream out;
    char line[256];
    std::snprintf(line, sizeof line, "%s: %dx%d, %dx%d samples/pixel, %d tiles, %d thread%s\n",
                  r.output.c_str(), r.settings.width, r.settings.height, r.settings.samplesPerAxis,
                  r.settings.samplesPerAxis, r.tiles, r.threads, r.threads == 1 ? "" : "s");
    out << line;
    if (r.geometry) {
        std::snprintf(line, sizeof line,
                      "time: %.3f s rendering, %.3f s setup (BVH of %zu primitives: %.3f s)\n",
                      r.seconds, r.setupSeconds, r.geometry->primitives, r.geometry->buildSeconds);
    } else {
        // The coordinator parsed the scene and shipped it; each worker built its own BVH.
        const size_t primitives = r.sceneCounts ? r.sceneCounts->bounded() : 0;
        std::snprintf(line, sizeof line,
                      "time: %.3f s rendering, %.3f s setup (scene of %zu primitives read once; "
                      "the workers build the BVH)\n",
                      r.seconds, r.setupSeconds, primitives);
    }
    out << line;
    std::snprintf(line, sizeof line,
                  "rays: %llu camera, %llu shadow, %llu reflection, %llu refraction; "
                  "%llu total, %.2f Mrays/s\n",
                  static_cast<unsigned long long>(r.rays.camera),
                  static_cast<unsigned long long>(r.rays.shadow),
                  static_cast<unsigned long long>(r.rays.reflection),
                  static_cast<unsigned long long>(r.rays.refraction),
                  static_cast<unsigned long long>(r.rays.total()), MraysPerSecond(r));
    out << line;
    if (r.farm.is_null()) return out.str();
    std::snprintf(line, sizeof line,
                  "farm: %.1f bytes/pixel on the wire, %.0f%% overhead, %d tiles requeued, "
                  "%d backup copies\n",
                  r.farm.value("bytes_per_pixel", 0.0), 100.0 * r.farm.value("overhead", 0.0),
                  r.farm.value("tiles_requeued", 0), r.farm.value("backup_copies", 0));
    out << line;
    out << CostLine(r.farm);
    if (const int reused = r.farm.value("tiles_reused", 0); reused > 0) {
        std::snprintf(line, sizeof line,
                      "farm: %d of %d tiles reused from the journal (--resume)\n", reused, r.tiles);
        out << line;
    }
    if (r.farm.contains("verify")) out << VerifyLine(r.farm["verify"]);
    for (const nlohmann::json& w : r.farm["workers"]) {
        std::snprintf(line, sizeof line,
                      "  worker %s on %s: %d tiles, %.2f Mrays, %.2f s busy (%s)\n",
                      w.value("id", "?").c_str(), w.value("host", "?").c_str(), w.value("tiles", 0),
                      double(w.value("rays", uint64_t(0))) * 1e-6, w.value("busy_seconds", 0.0),
                      w.value("state", "?").c_str());
        out << line;
    }
    return out.str();
}

}  // namespace rayfarm::cli
