#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include "api/output_image.h"
#include "cli/cli_progress.h"
#include "cli/cli_stats.h"
#include "cli/commands.h"
#include "cli/curve_key_flags.h"
#include "cli/exit_codes.h"
#include "cli/listen_endpoint.h"
#include "cli/memory_estimate.h"
#include "cli/render_setting_flags.h"
#include "cli/scene_flags.h"
#include "cli/scene_input.h"
#include "common/image/image.h"
#include "common/render/local_renderer.h"
#include "common/render/world.h"
#include "common/scene/load_scene.h"
#include "common/scene/load_world.h"
#include "common/util/stopwatch.h"
#include "coordinator/farm.h"
#include "coordinator/farm_journal.h"
#include "coordinator/stop_signals.h"

namespace rayfarm::cli {
namespace {

struct RenderFlags {
    SceneFlags scene;
    std::string output;
    RenderSettingFlags settings;
    int threads = 0;
    std::string stats;
    std::string transfer = "srgb";
    bool quiet = false;
    // The farm.
    std::optional<int> workers;
    std::string listen;
    CurveKeyFlags curve;
    int workerThreads = 1;
    double workerTimeout = 30;
    double tileTimeout = 0;
    bool noBackups = false;
    std::string preview;
    std::string journal;  // default: beside the output
    bool resume = false;
    double verify = 0;
    int testWorkerDelayMs = 0;           // tests: makes local workers slow enough to be interrupted
    uint64_t testMemoryAvailableMb = 0;  // tests: this machine's MemAvailable instead of /proc's
};

constexpr const char* kKnownExtensions[] = {".png", ".jpg", ".jpeg", ".tif", ".tiff",
                                            ".exr", ".hdr", ".bmp",  ".ppm", ".tga"};

// Checks before rendering that the output can be written and encoded, so a long render is
// never lost to a typo in its file name, a read-only folder or a missing image module.
Status CheckOutputPath(const std::string& path) {
    std::filesystem::path p(path);
    std::string ext = p.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    bool known = false;
    for (const char* k : kKnownExtensions) known = known || ext == k;
    if (!known) {
        return Status::Error(path + ": unknown image format '" + ext +
                             "' (use .png .jpg .tif .exr .hdr .bmp .ppm or .tga)");
    }
    return image::CheckCanWrite(path);
}

// Refuses, before anything is allocated, a render whose frame and tile buffers would not fit
// in this machine's available memory: 16384x16384 took 7.3 GB without a word. Returns
// kExitUsage after saying why, else 0.
int CheckItFits(const RenderFlags& flags, const render::RenderSettings& settings, int threads) {
    const std::optional<uint64_t> available = flags.testMemoryAvailableMb > 0
                                                  ? std::optional(flags.testMemoryAvailableMb << 20)
                                                  : MemoryAvailable();
    if (!available) return 0;  // not Linux, or no /proc: nothing to compare with
    const std::string refusal = MemoryRefusal(EstimateRenderMemory(settings, threads), *available);
    if (refusal.empty()) return 0;
    return Fail(Status::Error(refusal), kExitUsage);
}

// Objects and no light render black (or ambient only): worth a line, not a refusal, since a
// scene in progress may be lit later.
void WarnIfUnlit(const std::string& scene, size_t objects, size_t lights) {
    if (objects > 0 && lights == 0) {
        std::fprintf(stderr,
                     "rayfarm: warning: %s has objects but no light: only ambient light, if any, "
                     "will show\n",
                     scene.c_str());
    }
}

nlohmann::json FarmJson(const coordinator::FarmOutput& out) {
    nlohmann::json farm;
    int threads = 0;
    for (const coordinator::WorkerStats& w : out.workers) threads += w.threads;
    // The share of the workers' thread time not spent tracing: start-up, waiting, transfer.
    const double capacity = double(threads) * out.seconds;
    farm["overhead"] = capacity > 0 ? 1.0 - out.busySeconds / capacity : 0.0;
    // Where the rest went (coordinator/worker_costs.h): a fixed cost a worker pays to join, and
    // one each tile pays; -1 where no worker rendered enough tiles to tell.
    farm["join_seconds"] = out.joinSeconds;
    farm["overhead_seconds_per_tile"] = out.overheadSecondsPerTile;
    farm["bytes_received"] = out.bytesReceived;
    farm["bytes_sent"] = out.bytesSent;
    farm["bytes_per_pixel"] = out.bytesPerPixel;
    farm["bundles_sent"] = out.bundlesSent;
    farm["tiles_requeued"] = out.tilesRequeued;
    farm["tile_failures"] = out.tileFailures;
    farm["backup_copies"] = out.backupCopies;
    farm["backup_wins"] = out.backupWins;
    farm["tiles_timed_out"] = out.tilesTimedOut;
    farm["tiles_reused"] = out.tilesReused;
    farm["results_rejected"] = out.resultsRejected;
    farm["busy_seconds"] = out.busySeconds;
    farm["warnings"] = out.warnings;
    farm["workers"] = nlohmann::json::array();
    for (const coordinator::WorkerStats& w : out.workers) {
        farm["workers"].push_back({{"id", w.id},
                                   {"host", w.host},
                                   {"threads", w.threads},
                                   {"state", w.state},
                                   {"tiles", w.tiles},
                                   {"rays", w.rays.total()},
                                   {"busy_seconds", w.busySeconds},
                                   {"join_seconds", w.joinSeconds},
                                   {"overhead_seconds_per_tile", w.overheadSecondsPerTile}});
    }
    return farm;
}

// What --verify found (FarmOutput's verification counters).
nlohmann::json VerifyJson(const coordinator::FarmOutput& out) {
    return {{"tiles_checked", out.tilesChecked},
            {"mismatches", out.verifyMismatches},
            {"coordinator_renders", out.ownRenders},
            {"tiles_rerendered", out.tilesDiscarded},
            {"blocked", out.liars}};
}

// A render in this process: the world is loaded once (LoadWorld) and rendered on every core.
// Fills the settings, the image and the report; returns an exit code, 0 on success.
int RenderHere(const RenderFlags& flags, scene::SceneFormat format,
               const util::Stopwatch& setupClock, render::RenderSettings& settings,
               image::Image& image, RenderReport& report) {
    Expected<scene::LoadedWorld> loaded = LoadRenderWorld(flags.scene.path, format);
    if (!loaded) {
        std::fprintf(stderr, "%s\n", loaded.status().message().c_str());
        return kExitInput;
    }
    settings = MergeSettings(flags.settings, loaded->image);
    if (Status s = CheckMergedSettings(settings); !s.ok()) return Fail(s, kExitUsage);
    report.geometry = render::WorldGeometryStats(loaded->world);
    report.setupSeconds = setupClock.Seconds();
    const int threads =
        flags.threads > 0 ? flags.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    if (const int refused = CheckItFits(flags, settings, threads); refused != 0) return refused;
    WarnIfUnlit(flags.scene.path, report.geometry->primitives + report.geometry->planes,
                loaded->world.lights.size());
    ProgressReporter progress(!flags.quiet);
    render::RenderOutput out =
        render::RenderLocal(loaded->world, settings, threads,
                            [&](int done, int total) { progress.Update(done, total); });
    progress.Finish();
    image = std::move(out.image);
    report.rays = out.rays;
    report.seconds = out.seconds;
    report.tiles = out.tiles;
    report.threads = out.threads;
    return 0;
}

// A render on the farm: the scene is read and parsed once, its bytes become the bundle, and
// this process builds no world and no BVH (the workers do), so the report counts the scene.
int RenderOnTheFarm(const RenderFlags& flags, scene::SceneFormat format,
                    const util::Stopwatch& setupClock, const std::string& journalPath,
                    render::RenderSettings& settings, image::Image& image, RenderReport& report) {
    Expected<farm::FarmScene> read = ReadRenderFarmScene(flags.scene.path, format);
    if (!read) {
        std::fprintf(stderr, "%s\n", read.status().message().c_str());
        return kExitInput;
    }
    settings = MergeSettings(flags.settings, read->image);
    if (Status s = CheckMergedSettings(settings); !s.ok()) return Fail(s, kExitUsage);
    report.sceneCounts = read->counts;
    report.setupSeconds = setupClock.Seconds();
    // The coordinator holds the frame; local workers' threads hold tiles on this machine too.
    const int localThreads = flags.workers.value_or(0) * flags.workerThreads;
    if (const int refused = CheckItFits(flags, settings, localThreads); refused != 0) {
        return refused;
    }
    WarnIfUnlit(flags.scene.path, read->counts.bounded() + read->counts.planes,
                read->counts.lights);
    coordinator::FarmOptions options;
    options.localWorkers = flags.workers.value_or(0);
    options.threadsPerWorker = flags.workerThreads;
    options.listen = flags.listen;
    flags.curve.ApplyTo(options);
    options.workerTimeoutSeconds = flags.workerTimeout;
    options.previewPath = flags.preview;
    options.tileTimeoutSeconds = flags.tileTimeout;
    options.speculate = !flags.noBackups;
    options.progressBar = !flags.quiet;
    options.journalPath = journalPath;
    options.resume = flags.resume;
    options.verifyFraction = flags.verify;
    if (flags.testWorkerDelayMs > 0) {
        options.localWorkerArgs.push_back("--test-tile-delay-ms=" +
                                          std::to_string(flags.testWorkerDelayMs));
    }
    Expected<coordinator::FarmOutput> out =
        coordinator::RenderOnFarm(read->bundle, settings, options);
    if (!out) {
        // The shell's convention for a command ended by a signal: 128 + its number.
        const int signal = coordinator::StopSignals::Received();
        return Fail(out.status(), signal != 0 ? kExitSignalBase + signal : kExitFarm);
    }
    image = std::move(out->image);
    report.rays = out->rays;
    report.seconds = out->seconds;
    report.tiles = out->tiles;
    // Every worker's threads, remote ones included: local workers alone said "0 threads" for
    // a farm of remote workers.
    report.threads = 0;
    for (const coordinator::WorkerStats& w : out->workers) report.threads += w.threads;
    report.farm = FarmJson(*out);
    if (flags.verify > 0) report.farm["verify"] = VerifyJson(*out);
    return 0;
}

// The checks of the command line that CLI11 cannot make alone, before anything is read:
// the first problem, or ok.
Status CheckFlags(const RenderFlags& flags, bool onFarm) {
    if (Status s = CheckOutputPath(flags.output); !s.ok()) return s;
    if (!flags.listen.empty()) {
        if (Status s = CheckListenEndpoint(flags.listen); !s.ok()) return s;
    }
    if ((flags.resume || !flags.journal.empty() || flags.verify > 0) && !onFarm) {
        return Status::Error(
            "--resume, --journal and --verify are for farm renders (--workers or --listen)");
    }
    if (!flags.preview.empty() && !onFarm) {
        // A render in this process has no tiles arriving to show; refused rather than ignored.
        return Status::Error(
            "--preview is for farm renders (--workers or --listen); a render in this process "
            "writes only its output");
    }
    return Status::Ok();
}

// Writes the image with the scene, the settings and this build in its metadata.
Status WriteOutput(const RenderFlags& flags, const render::RenderSettings& settings,
                   const image::Image& image) {
    // The options the service writes its final images with too: `rayfarm wait` gets these bytes.
    return image::WriteImage(
        flags.output, image,
        api::RenderOutputOptions(
            flags.scene.path, settings,
            flags.transfer == "linear" ? image::Transfer::kLinear : image::Transfer::kSrgb));
}

// The closing summary on stdout (unless --quiet) and as JSON in --stats.
Status WriteSummary(const RenderFlags& flags, const RenderReport& report) {
    if (!flags.quiet) std::fputs(FormatSummary(report).c_str(), stdout);
    if (flags.stats.empty()) return Status::Ok();
    std::ofstream json(flags.stats);
    json << ToJson(report).dump(2) << "\n";
    if (!json) return Status::Error(flags.stats + ": cannot write stats");
    return Status::Ok();
}

int RunRender(const RenderFlags& flags) {
    util::Stopwatch setupClock;
    const bool onFarm = flags.workers.has_value() || !flags.listen.empty();
    if (Status s = CheckFlags(flags, onFarm); !s.ok()) return Fail(s, kExitUsage);
    const scene::SceneFormat format = flags.scene.Format();

    render::RenderSettings settings;
    image::Image image;
    RenderReport report;
    report.scene = flags.scene.path;
    report.output = flags.output;
    const std::string journalPath =
        flags.journal.empty() ? coordinator::DefaultJournalPath(flags.output) : flags.journal;
    const int rendered =
        onFarm ? RenderOnTheFarm(flags, format, setupClock, journalPath, settings, image, report)
               : RenderHere(flags, format, setupClock, settings, image, report);
    if (rendered != 0) return rendered;
    report.settings = settings;

    if (Status s = WriteOutput(flags, settings, image); !s.ok()) return Fail(s, kExitWrite);
    if (onFarm) {
        // The image holds every tile now: nothing is left to resume.
        std::error_code ignored;
        std::filesystem::remove(journalPath, ignored);
    }
    if (Status s = WriteSummary(flags, report); !s.ok()) return Fail(s, kExitWrite);
    return 0;
}

// What to render, how, and what to write: the flags of every render.
void AddRenderFlags(CLI::App* cmd, RenderFlags* flags) {
    AddSceneFlags(*cmd, flags->scene,
                  "scene file (.sdl or .nff), or a scene bundle (.rfb: rayfarm bundle)");
    cmd->add_option("-o,--output", flags->output,
                    "output image; format by extension: .png .jpg .tif .exr .hdr")
        ->required();
    AddRenderSettingFlags(*cmd, flags->settings);
    cmd->add_option("--threads", flags->threads,
                    "render threads in this process (default: every core)")
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--transfer", flags->transfer,
                    "8/16-bit outputs: srgb (display-ready) or linear; float outputs stay linear")
        ->capture_default_str()
        ->check(CLI::IsMember({"srgb", "linear"}));
    cmd->add_option("--stats", flags->stats, "write the closing summary as JSON to this file");
    cmd->add_flag("-q,--quiet", flags->quiet, "no progress and no summary");
}

// The flags of a farm render (--workers or --listen), and the hidden test hooks.
void AddFarmFlags(CLI::App* cmd, RenderFlags* flags) {
    cmd->add_option("--workers", flags->workers,
                    "render on a farm of this many local rayfarm-worker processes")
        ->check(CLI::Range(0, 256));
    cmd->add_option("--worker-threads", flags->workerThreads, "threads per local worker")
        ->capture_default_str()
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--listen", flags->listen,
                    "also accept remote workers on this endpoint, e.g. tcp://*:5555");
    AddCurveKeyFlags(*cmd, flags->curve, "farm renders: ");
    cmd->add_option("--worker-timeout", flags->workerTimeout,
                    "fail if no worker is connected for this many seconds")
        ->capture_default_str()
        ->check(CLI::Range(0.1, 86400.0));
    cmd->add_option("--tile-timeout", flags->tileTimeout,
                    "farm renders: give a tile up and requeue it after this many seconds on one "
                    "worker (0: never)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1e9));
    cmd->add_flag("--no-backups", flags->noBackups,
                  "farm renders: never send a second copy of a straggling tile to an idle worker");
    cmd->add_option("--preview", flags->preview,
                    "farm renders: rewrite this image every few seconds while tiles arrive");
    cmd->add_option("--journal", flags->journal,
                    "farm renders: the journal of finished tiles that --resume continues from "
                    "(default: OUTPUT.rayfarm-journal)");
    cmd->add_flag("--resume", flags->resume,
                  "farm renders: continue an interrupted render from its journal (the same "
                  "command plus --resume); refused if the scene or settings changed");
    cmd->add_option("--verify", flags->verify,
                    "farm renders: render this fraction of the tiles (chosen from the seed) a "
                    "second time on another worker and compare the bytes; a worker caught "
                    "lying is blocked and its tiles rendered again")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--test-worker-delay-ms", flags->testWorkerDelayMs)->group("");
    cmd->add_option("--test-memory-available-mb", flags->testMemoryAvailableMb)->group("");
}

}  // namespace

void RegisterRenderCommand(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<RenderFlags>();
    CLI::App* cmd = app.add_subcommand(
        "render",
        "Render a scene (SDL or NFF, or a bundle of one made by rayfarm bundle) to an image");
    AddRenderFlags(cmd, flags.get());
    AddFarmFlags(cmd, flags.get());
    cmd->callback([flags, &exitCode] { exitCode = RunRender(*flags); });
}

}  // namespace rayfarm::cli
