#include "trade/study.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <utility>
#include <vector>

#include "common/render/world.h"
#include "common/scene/load_world.h"
#include "common/util/stopwatch.h"
#include "trade/budget.h"
#include "trade/measurement.h"
#include "trade/pareto_front.h"
#include "trade/plot.h"
#include "trade/report.h"
#include "trade/sweep_plan.h"

namespace rayfarm::trade {
namespace {

namespace fs = std::filesystem;

// Prints `message` as `rayfarm` prints its errors and ends the study with `end`.
StudyEnd Fail(StudyEnd end, const std::string& message) {
    std::fprintf(stderr, "rayfarm: error: %s\n", message.c_str());
    return end;
}

// The world to render and every file the scene read (the reference cache's key).
struct LoadedScene {
    render::World world;
    std::vector<std::string> filesRead;
};

// The scene loaded, or nothing after printing why.
std::optional<LoadedScene> LoadStudyScene(const std::string& path) {
    scene::DiskFileSource files;
    Expected<scene::LoadedWorld> loaded =
        scene::LoadWorld(path, scene::FormatFromPath(path), files);
    if (!loaded) {
        // A scene's error begins with its file (and line and column) and says "error".
        std::fprintf(stderr, "%s\n", loaded.status().message().c_str());
        return std::nullopt;
    }
    return LoadedScene{std::move(loaded->world), files.filesRead()};
}

// The settings every setting of the sweep starts from: the image's size and the seed.
render::RenderSettings SweepBase(const StudyOptions& options) {
    render::RenderSettings base;
    base.width = options.width;
    base.height = options.height;
    base.seed = options.seed;
    return base;
}

// Every setting of the plan measured, in plan order, until the budget would be overrun.
Expected<std::vector<TradePoint>> RunSweep(const StudyOptions& options, const LoadedScene& scene,
                                           const image::Image& reference, int threads) {
    std::vector<TradePoint> plan =
        PlanSweep(SweepBase(options), options.maxSpp, options.reference.maxDepth);
    if (!options.curves.empty()) {
        std::erase_if(plan, [&](const TradePoint& p) {
            return std::find(options.curves.begin(), options.curves.end(), CurveOf(p.family)) ==
                   options.curves.end();
        });
    }
    std::vector<TradePoint> points;
    util::Stopwatch budgetClock;
    double longest = 0;
    for (const TradePoint& planned : plan) {
        if (!BudgetAllowsNext(budgetClock.Seconds(), longest, options.repeats, options.budget,
                              points.size())) {
            if (!options.quiet) {
                std::printf("budget of %.0f s reached: %zu of %zu settings measured\n",
                            options.budget, points.size(), plan.size());
            }
            break;
        }
        Expected<TradePoint> p = Measure(planned, scene.world, reference, threads, options.repeats);
        if (!p) return p.status();
        longest = std::max(longest, p->seconds);
        points.push_back(*p);
        if (!options.quiet) {
            std::printf("  %-18s %8.3f s  %6.2f dB  SSIM %.4f\n", ShortLabel(p->settings).c_str(),
                        p->seconds, p->psnr, p->ssim);
            std::fflush(stdout);
        }
    }
    return points;
}

std::string PlotTitle(const StudyOptions& options, int threads) {
    const ReferenceQuality& r = options.reference;
    return "rayfarm trade: " + options.scene + ", " + std::to_string(options.width) + "x" +
           std::to_string(options.height) + ", reference " + std::to_string(r.samplesPerAxis) +
           "x" + std::to_string(r.samplesPerAxis) + " spp, " + std::to_string(r.lightSamples) +
           " light samples, depth " + std::to_string(r.maxDepth) + ", " + std::to_string(threads) +
           " threads";
}

// The study's files, named after the scene, in its output folder.
struct ReportPaths {
    std::string csv, data, script, png;
};

ReportPaths ReportPathsFor(const StudyOptions& options) {
    const fs::path outDir(options.out);
    const std::string stem = fs::path(options.scene).stem().string();
    auto path = [&](const char* extension) { return (outDir / (stem + extension)).string(); };
    return {path(".csv"), path(".dat"), path(".gp"), path(".png")};
}

// Writes the CSV, the plot's data and its script. Error: a file cannot be written.
Status WriteReports(const StudyOptions& options, const ReportPaths& paths,
                    const std::vector<TradePoint>& points, int threads) {
    const std::vector<std::string> families = FamiliesInOrder(points);
    const std::string script =
        GnuplotScript(paths.data, paths.png, PlotTitle(options, threads), families, points);
    for (const auto& [path, text] : std::vector<std::pair<std::string, std::string>>{
             {paths.csv, TradeCsv(points)},
             {paths.data, GnuplotData(points, families)},
             {paths.script, script}}) {
        std::ofstream file(path);
        file << text;
        if (!file) return Status::Error(path + ": cannot write");
    }
    return Status::Ok();
}

// The reports written, the front and the answer printed, the plot drawn.
StudyEnd Report(const StudyOptions& options, const std::vector<TradePoint>& points, int threads) {
    const ReportPaths paths = ReportPathsFor(options);
    if (Status s = WriteReports(options, paths, points, threads); !s.ok()) {
        return Fail(StudyEnd::kFailed, s.message());
    }
    std::fputs(FrontSummary(points, options.targetPsnr).c_str(), stdout);
    std::printf("wrote %s\n", paths.csv.c_str());
    if (Status s = RunGnuplot(paths.script); !s.ok()) return Fail(StudyEnd::kFailed, s.message());
    std::printf("wrote %s\n", paths.png.c_str());
    if (options.targetPsnr && !CheapestReaching(points, *options.targetPsnr)) {
        return StudyEnd::kTargetMissed;
    }
    return StudyEnd::kDone;
}

}  // namespace

StudyEnd RunStudy(const StudyOptions& options) {
    const std::optional<LoadedScene> scene = LoadStudyScene(options.scene);
    if (!scene) return StudyEnd::kBadInput;
    std::error_code ec;
    fs::create_directories(options.out, ec);
    if (ec) return Fail(StudyEnd::kBadInput, options.out + ": " + ec.message());
    const int threads = options.threads > 0
                            ? options.threads
                            : int(std::max(1u, std::thread::hardware_concurrency()));

    const render::RenderSettings reference =
        ReferenceSettings(SweepBase(options), options.reference);
    Expected<std::string> referencePath =
        ReferenceCachePath(options.out, options.scene, scene->filesRead, reference);
    if (!referencePath) return Fail(StudyEnd::kBadInput, referencePath.status().message());
    Expected<image::Image> referenceImage = LoadOrRenderReference(
        *referencePath, options.scene, scene->world, reference, threads, options.quiet);
    if (!referenceImage) return Fail(StudyEnd::kFailed, referenceImage.status().message());

    Expected<std::vector<TradePoint>> points = RunSweep(options, *scene, *referenceImage, threads);
    if (!points) {
        return Fail(StudyEnd::kFailed, *referencePath + ": " + points.status().message());
    }
    return Report(options, *points, threads);
}

}  // namespace rayfarm::trade
