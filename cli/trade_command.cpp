// `rayfarm trade SCENE`: what each quality setting costs in time and buys in accuracy.
//
// A reference is rendered once with far more samples than any setting tried (cached in the
// output folder by a hash of the scene's bytes and the reference settings); then every setting
// of a sweep is rendered and compared with it: wall time (median of --repeats), rays traced,
// RMSE and PSNR (common/image/compare.h) and SSIM (common/image/ssim.h). The results go to a
// CSV and, through gnuplot, to a PNG of error against time with the Pareto front labelled.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/image/compare.h"
#include "common/image/image.h"
#include "common/image/ssim.h"
#include "common/net/hash.h"
#include "common/render/local_renderer.h"
#include "common/render/world.h"
#include "common/scene/load_scene.h"
#include "common/util/stopwatch.h"
#include "cli/commands.h"
#include "trade/trade_front.h"

namespace rayfarm::cli {
namespace {

namespace fs = std::filesystem;

struct TradeFlags {
    std::string scene;
    std::string out = "out/trade";
    double budget = 600;  // seconds for the sweep, the reference not included
    std::optional<double> targetPsnr;
    int width = 320, height = 240;
    int repeats = 1;
    int threads = 0;
    uint64_t seed = 0;
    int refSpp = 16;
    int refLightSamples = 16;
    int refDepth = 16;
    int maxSpp = 8;
    bool quiet = false;
};

// The settings to try, cheapest first, so that a budget cuts the costly end of each sweep.
// One knob at a time from a base, plus a grid of the two knobs that interact (camera samples
// and shadow rays), since the best use of a time budget mixes them.
std::vector<TradePoint> PlanSweep(const render::RenderSettings& base, int maxSpp, int maxDepth) {
    std::vector<TradePoint> plan;
    auto add = [&](const std::string& family, int spp, int lightSamples, int depth,
                   render::FilterKind filter) {
        TradePoint p;
        p.family = family;
        p.settings = base;
        p.settings.samplesPerAxis = spp;
        p.settings.lightSamples = lightSamples;
        p.settings.maxDepth = depth;
        p.settings.filter = filter;
        for (const TradePoint& q : plan) {
            if (q.settings.Describe() == p.settings.Describe()) return;  // already planned
        }
        plan.push_back(p);
    };
    const auto gaussian = render::FilterKind::kGaussian, box = render::FilterKind::kBox;
    const int depth = std::min(8, maxDepth);
    for (int n = 1; n <= maxSpp; ++n) {
        add("spp (= gloss/translucency samples)", n, 1, depth, gaussian);
    }
    for (int l = 1; l <= 8; ++l) add("light samples", 2, l, depth, gaussian);
    for (int d = 1; d <= std::min(8, maxDepth); ++d) add("depth limit", 4, 2, d, gaussian);
    for (int n = 1; n <= maxSpp; n *= 2) add("box filter", n, 2, depth, box);
    for (int n = 1; n <= maxSpp; n *= 2) {
        for (int l = 1; l <= 8; l *= 2) add("spp x light samples", n, l, depth, gaussian);
    }
    // Cost estimate: camera samples times (one eye ray + the shadow rays of a soft light).
    auto cost = [](const TradePoint& p) {
        const double n = p.settings.samplesPerAxis;
        return n * n * (1.0 + p.settings.lightSamples) * (1.0 + 0.1 * p.settings.maxDepth);
    };
    std::stable_sort(plan.begin(), plan.end(),
                     [&](const TradePoint& a, const TradePoint& b) { return cost(a) < cost(b); });
    return plan;
}

std::string HexDigest(uint64_t value) {
    char buffer[17];
    std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(value));
    return buffer;
}

Expected<std::string> ReadBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status::Error(path + ": cannot read");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return bytes.str();
}

// Looks for an executable `name` on PATH.
bool OnPath(const std::string& name) {
    const char* path = std::getenv("PATH");
    if (!path) return false;
    std::stringstream folders(path);
    std::string folder;
    while (std::getline(folders, folder, ':')) {
        if (folder.empty()) continue;
        const fs::path candidate = fs::path(folder) / name;
        if (::access(candidate.c_str(), X_OK) == 0) return true;
    }
    return false;
}

// Runs `gnuplot script` without a shell; errors say what went wrong.
Status RunGnuplot(const std::string& script) {
    if (!OnPath("gnuplot")) {
        return Status::Error("gnuplot is not installed (Debian: apt-get install gnuplot-nox); "
                             "the CSV and the gnuplot script were written, the PNG was not");
    }
    const pid_t child = ::fork();
    if (child < 0) return Status::Error("cannot start gnuplot");
    if (child == 0) {
        ::execlp("gnuplot", "gnuplot", script.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    int status = 0;
    if (::waitpid(child, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        return Status::Error("gnuplot failed on " + script);
    }
    return Status::Ok();
}

struct Measured {
    image::Image image;
    double seconds = 0;
    uint64_t rays = 0;
};

Measured RenderTimed(const render::World& world, const render::RenderSettings& settings,
                     int threads, int repeats) {
    Measured m;
    std::vector<double> times;
    for (int r = 0; r < repeats; ++r) {
        render::RenderOutput out = render::RenderLocal(world, settings, threads);
        times.push_back(out.seconds);
        m.rays = out.rays.total();
        if (r == 0) m.image = std::move(out.image);  // the same bytes every time
    }
    std::sort(times.begin(), times.end());
    const size_t mid = times.size() / 2;
    m.seconds = times.size() % 2 ? times[mid] : 0.5 * (times[mid - 1] + times[mid]);
    return m;
}

int RunTrade(const TradeFlags& flags) {
    const scene::SceneFormat format = scene::FormatFromPath(flags.scene);
    scene::DiskFileSource files;
    Expected<scene::Scene> loaded = scene::LoadScene(flags.scene, format, files);
    if (!loaded) {
        std::fprintf(stderr, "%s\n", loaded.status().message().c_str());
        return 2;
    }
    Expected<render::World> world = render::BuildWorld(*loaded, files);
    if (!world) {
        std::fprintf(stderr, "rayfarm: error: %s\n", world.status().message().c_str());
        return 2;
    }
    std::error_code ec;
    fs::create_directories(flags.out, ec);
    if (ec) {
        std::fprintf(stderr, "rayfarm: error: %s: %s\n", flags.out.c_str(), ec.message().c_str());
        return 2;
    }
    const int threads = flags.threads > 0 ? flags.threads
                                          : int(std::max(1u, std::thread::hardware_concurrency()));

    render::RenderSettings base;
    base.width = flags.width;
    base.height = flags.height;
    base.seed = flags.seed;
    render::RenderSettings reference = base;
    reference.samplesPerAxis = flags.refSpp;
    reference.lightSamples = flags.refLightSamples;
    reference.maxDepth = flags.refDepth;
    // A different seed from the sweep's: the reference must not share the settings' noise.
    reference.seed = flags.seed + 0x9e3779b97f4a7c15ULL;

    // The cache key: every byte the scene read (file and assets, in order) and the settings.
    net::Fnv1a64 hash;
    for (const std::string& path : files.filesRead()) {
        Expected<std::string> bytes = ReadBytes(path);
        if (!bytes) {
            std::fprintf(stderr, "rayfarm: error: %s\n", bytes.status().message().c_str());
            return 2;
        }
        hash.UpdateField(path);
        hash.UpdateField(*bytes);
    }
    hash.UpdateField(reference.Describe());
    const std::string stem = fs::path(flags.scene).stem().string();
    const fs::path outDir(flags.out);
    const std::string referencePath =
        (outDir / (stem + "_reference_" + HexDigest(hash.digest()) + ".exr")).string();

    image::Image referenceImage;
    if (fs::exists(referencePath)) {
        Expected<image::Image> cached = image::ReadImage(referencePath);
        if (!cached) {
            std::fprintf(stderr, "rayfarm: error: %s\n", cached.status().message().c_str());
            return 1;
        }
        referenceImage = std::move(*cached);
        if (!flags.quiet) std::printf("reference: %s (cached)\n", referencePath.c_str());
    } else {
        if (!flags.quiet) {
            std::printf("reference: rendering %s ...\n", reference.Describe().c_str());
            std::fflush(stdout);
        }
        render::RenderOutput out = render::RenderLocal(*world, reference, threads);
        image::WriteOptions write;
        write.metadata["rayfarm:scene"] = flags.scene;
        write.metadata["rayfarm:settings"] = reference.Describe();
        if (Status s = image::WriteImage(referencePath, out.image, write); !s.ok()) {
            std::fprintf(stderr, "rayfarm: error: %s\n", s.message().c_str());
            return 1;
        }
        if (!flags.quiet) {
            std::printf("reference: %.1f s, %llu rays -> %s\n", out.seconds,
                        static_cast<unsigned long long>(out.rays.total()), referencePath.c_str());
        }
        referenceImage = std::move(out.image);
    }

    std::vector<TradePoint> plan = PlanSweep(base, flags.maxSpp, flags.refDepth);
    std::vector<TradePoint> points;
    util::Stopwatch budgetClock;
    double longest = 0;
    for (TradePoint& p : plan) {
        // Stop before a setting that would likely overrun: the plan is in order of cost, so the
        // next one takes at least as long as the longest so far.
        if (budgetClock.Seconds() + longest * flags.repeats > flags.budget && !points.empty()) {
            if (!flags.quiet) {
                std::printf("budget of %.0f s reached: %zu of %zu settings measured\n",
                            flags.budget, points.size(), plan.size());
            }
            break;
        }
        Measured m = RenderTimed(*world, p.settings, threads, flags.repeats);
        longest = std::max(longest, m.seconds);
        Expected<image::Comparison> c = image::Compare(m.image, referenceImage);
        Expected<double> ssim = image::Ssim(m.image, referenceImage);
        if (!c || !ssim) {
            std::fprintf(stderr, "rayfarm: error: %s: %s\n", referencePath.c_str(),
                         (!c ? c.status() : ssim.status()).message().c_str());
            return 1;
        }
        p.seconds = m.seconds;
        p.rays = m.rays;
        p.rmse = c->rmse;
        p.psnr = c->psnr;
        p.ssim = *ssim;
        points.push_back(p);
        if (!flags.quiet) {
            std::printf("  %-18s %8.3f s  %6.2f dB  SSIM %.4f\n", ShortLabel(p.settings).c_str(),
                        p.seconds, p.psnr, p.ssim);
            std::fflush(stdout);
        }
    }

    // Families in the order they were planned, for the plot's key.
    std::vector<std::string> families;
    for (const TradePoint& p : points) {
        if (std::find(families.begin(), families.end(), p.family) == families.end()) {
            families.push_back(p.family);
        }
    }
    const std::string csvPath = (outDir / (stem + ".csv")).string();
    const std::string dataPath = (outDir / (stem + ".dat")).string();
    const std::string scriptPath = (outDir / (stem + ".gp")).string();
    const std::string pngPath = (outDir / (stem + ".png")).string();
    const std::string title = "rayfarm trade: " + flags.scene + ", " + std::to_string(flags.width) +
                              "x" + std::to_string(flags.height) + ", reference " +
                              std::to_string(flags.refSpp) + "x" + std::to_string(flags.refSpp) +
                              " spp, " + std::to_string(flags.refLightSamples) +
                              " light samples, depth " + std::to_string(flags.refDepth) + ", " +
                              std::to_string(threads) + " threads";
    for (const auto& [path, text] :
         std::vector<std::pair<std::string, std::string>>{
             {csvPath, TradeCsv(points)},
             {dataPath, GnuplotData(points, families)},
             {scriptPath, GnuplotScript(dataPath, pngPath, title, families, points)}}) {
        std::ofstream file(path);
        file << text;
        if (!file) {
            std::fprintf(stderr, "rayfarm: error: %s: cannot write\n", path.c_str());
            return 1;
        }
    }

    std::printf("\nPareto front of %zu settings measured (each cuts the RMSE of every faster "
                "one by 1%% or more):\n",
                points.size());
    std::fputs(TradeTable(points).c_str(), stdout);
    std::printf("Gloss and translucency samples are the camera samples: each of the NxN samples of "
                "a pixel takes one stratum of every lobe, so 'spp' sweeps them too.\n");
    if (flags.targetPsnr) {
        const std::optional<size_t> best = CheapestReaching(points, *flags.targetPsnr);
        if (best) {
            const TradePoint& p = points[*best];
            std::printf("cheapest setting reaching %.1f dB: %s (%.3f s, %.2f dB, SSIM %.4f): "
                        "--spp %d --light-samples %d --max-depth %d --filter %s\n",
                        *flags.targetPsnr, ShortLabel(p.settings).c_str(), p.seconds, p.psnr,
                        p.ssim, p.settings.samplesPerAxis, p.settings.lightSamples,
                        p.settings.maxDepth,
                        p.settings.filter == render::FilterKind::kBox ? "box" : "gaussian");
        } else {
            std::printf("no setting measured reaches %.1f dB\n", *flags.targetPsnr);
        }
    }
    std::printf("wrote %s\n", csvPath.c_str());
    if (Status s = RunGnuplot(scriptPath); !s.ok()) {
        std::fprintf(stderr, "rayfarm: error: %s\n", s.message().c_str());
        return 1;
    }
    std::printf("wrote %s\n", pngPath.c_str());
    if (flags.targetPsnr && !CheapestReaching(points, *flags.targetPsnr)) return 3;
    return 0;
}

}  // namespace

void RegisterTradeCommand(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<TradeFlags>();
    CLI::App* cmd = app.add_subcommand(
        "trade", "Measure what each quality setting costs in time and buys in accuracy against a "
                 "high-sample reference: CSV, a plot of the Pareto front, the cheapest setting "
                 "reaching --target-psnr");
    cmd->add_option("scene", flags->scene, "scene file (.sdl or .nff)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--out", flags->out, "folder for the reference cache, CSV and plot")
        ->capture_default_str();
    cmd->add_option("--budget", flags->budget,
                    "seconds the sweep may take (the reference not included); the costliest "
                    "settings are left out first")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1e7));
    cmd->add_option("--target-psnr", flags->targetPsnr,
                    "name the cheapest setting reaching this PSNR in dB (exit 3 if none does)");
    cmd->add_option("--width", flags->width, "image width")
        ->capture_default_str()
        ->check(CLI::Range(8, 16384));
    cmd->add_option("--height", flags->height, "image height")
        ->capture_default_str()
        ->check(CLI::Range(8, 16384));
    cmd->add_option("--repeats", flags->repeats, "renders per setting; the time is their median")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    cmd->add_option("--threads", flags->threads, "render threads (default: every core)")
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--seed", flags->seed, "root of every random number")->capture_default_str();
    cmd->add_option("--ref-spp", flags->refSpp, "N of the reference's NxN samples per pixel")
        ->capture_default_str()
        ->check(CLI::Range(1, 64));
    cmd->add_option("--ref-light-samples", flags->refLightSamples,
                    "shadow rays per light per sample in the reference")
        ->capture_default_str()
        ->check(CLI::Range(1, 256));
    cmd->add_option("--ref-depth", flags->refDepth, "depth limit of the reference")
        ->capture_default_str()
        ->check(CLI::Range(1, 64));
    cmd->add_option("--max-spp", flags->maxSpp, "largest N of the NxN samples swept")
        ->capture_default_str()
        ->check(CLI::Range(1, 16));
    cmd->add_flag("-q,--quiet", flags->quiet, "print only the front and the answer");
    cmd->callback([flags, &exitCode] { exitCode = RunTrade(*flags); });
}

}  // namespace rayfarm::cli
