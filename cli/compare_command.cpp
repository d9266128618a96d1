#include <cmath>
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "common/image/compare.h"

namespace rayfarm::cli {
namespace {

struct CompareFlags {
    std::string a, b;
    double tolerance = 0;  // largest allowed absolute difference of any channel
};

int RunCompare(const CompareFlags& flags) {
    Expected<image::Comparison> c = image::CompareFiles(flags.a, flags.b);
    if (!c) {
        std::fprintf(stderr, "rayfarm: error: %s\n", c.status().message().c_str());
        return kExitInput;
    }
    std::printf("rmse %.9g\npsnr %s dB\nmax-abs-difference %.9g\ndiffering-pixels %zu of %zu\n",
                c->rmse, std::isinf(c->psnr) ? "inf" : std::to_string(c->psnr).c_str(),
                c->maxAbsDifference, c->differingPixels, c->pixels);
    const bool same =
        flags.tolerance > 0 ? c->maxAbsDifference <= flags.tolerance : c->differingPixels == 0;
    std::printf("%s\n",
                same ? (c->differingPixels == 0 ? "identical" : "within tolerance") : "different");
    return same ? kExitDone : kExitAnswerNo;
}

}  // namespace

void RegisterCompareCommand(CLI::App& app, int& exitCode) {
    auto flags = std::make_shared<CompareFlags>();
    CLI::App* cmd = app.add_subcommand(
        "compare",
        "Compare two images: RMSE, PSNR, max difference, differing pixels; exit 0 iff "
        "identical (or within --tolerance), 1 otherwise, 3 when one cannot be read");
    cmd->add_option("a", flags->a, "first image")->required();
    cmd->add_option("b", flags->b, "second image")->required();
    cmd->add_option("--tolerance", flags->tolerance,
                    "largest absolute difference of a channel (linear values) still accepted")
        ->check(CLI::Range(0.0, 1e30));
    cmd->callback([flags, &exitCode] { exitCode = RunCompare(*flags); });
}

}  // namespace rayfarm::cli
