// `rayfarm trade SCENE`: the flags of the speed-accuracy study (trade/study.h, docs/trade.md).
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "common/settings/setting_table.h"
#include "trade/study.h"
#include "trade/sweep_plan.h"

namespace rayfarm::cli {

namespace {

// The study's own ending, in the table every verb shares (cli/exit_codes.h).
int TradeExitCode(trade::StudyEnd end) {
    switch (end) {
        case trade::StudyEnd::kDone:
            return kExitDone;
        case trade::StudyEnd::kTargetMissed:
            return kExitAnswerNo;
        case trade::StudyEnd::kBadInput:
            return kExitInput;
        case trade::StudyEnd::kFailed:
            return kExitWrite;
    }
    return kExitWrite;
}

}  // namespace

void RegisterTradeCommand(CLI::App& app, int& exitCode) {
    // The study's own floor of 8 pixels a side; the upper limits are the table's.
    constexpr int kMinSide = 8;
    auto flags = std::make_shared<trade::StudyOptions>();
    CLI::App* cmd = app.add_subcommand(
        "trade",
        "Measure what each quality setting costs in time and buys in accuracy against a "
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
                    "name the cheapest setting reaching this PSNR in dB (exit 1 if none does)");
    cmd->add_option("--width", flags->width, "image width")
        ->capture_default_str()
        ->check(CLI::Range(kMinSide, settings::kWidth.max));
    cmd->add_option("--height", flags->height, "image height")
        ->capture_default_str()
        ->check(CLI::Range(kMinSide, settings::kHeight.max));
    cmd->add_option("--repeats", flags->repeats,
                    "renders per setting at least (short ones repeat up to 0.25 s); the time is "
                    "their median")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    cmd->add_option("--threads", flags->threads, "render threads (default: every core)")
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--seed", flags->seed, "root of every random number")->capture_default_str();
    cmd->add_option("--ref-spp", flags->reference.samplesPerAxis,
                    "N of the reference's NxN samples per pixel")
        ->capture_default_str()
        ->check(CLI::Range(settings::kSamplesPerAxis.min, settings::kSamplesPerAxis.max));
    cmd->add_option("--ref-light-samples", flags->reference.lightSamples,
                    "shadow rays per light per sample in the reference")
        ->capture_default_str()
        ->check(CLI::Range(settings::kLightSamples.min, settings::kLightSamples.max));
    cmd->add_option("--ref-depth", flags->reference.maxDepth, "depth limit of the reference")
        ->capture_default_str()
        ->check(CLI::Range(1, settings::kMaxDepth.max));  // a black reference measures nothing
    cmd->add_option("--max-spp", flags->maxSpp, "largest N of the NxN samples swept")
        ->capture_default_str()
        ->check(CLI::Range(1, 16));
    cmd->add_option("--curves", flags->curves,
                    "only these curves of the sweep: spp, light, depth, box, grid (spp x light "
                    "samples), adaptive (default: all)")
        ->delimiter(',')
        ->check(CLI::IsMember(
            std::vector<std::string>(std::begin(trade::kCurves), std::end(trade::kCurves))));
    cmd->add_flag("-q,--quiet", flags->quiet, "print only the front and the answer");
    cmd->callback([flags, &exitCode] { exitCode = TradeExitCode(trade::RunStudy(*flags)); });
}

}  // namespace rayfarm::cli
