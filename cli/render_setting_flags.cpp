#include "cli/render_setting_flags.h"

#include <charconv>
#include <limits>
#include <sstream>
#include <type_traits>

namespace rayfarm::cli {
namespace {

template <typename T>
std::string NumberText(T value) {
    std::ostringstream out;
    out << value;
    return out.str();
}

// The table's own test of a value, worded as CLI11's Range words it. Not CLI::Range itself:
// that lets "nan" through a float range (no comparison with NaN is true), which the wire
// check would then refuse.
template <typename T>
CLI::Validator InRange(const settings::Setting<T>& setting) {
    const std::string range = NumberText(setting.min) + " to " + NumberText(setting.max);
    return CLI::Validator(
        [setting, range](std::string& input) -> std::string {
            T value{};
            const char* end = input.data() + input.size();
            const auto [stop, error] = std::from_chars(input.data(), end, value);
            if (error != std::errc() || stop != end || !setting.Admits(value)) {
                return "Value " + input + " not in range " + range;
            }
            return std::string();
        },
        std::string(std::is_integral_v<T> ? "INT" : "FLOAT") + " in [" + NumberText(setting.min) +
            " - " + NumberText(setting.max) + "]");
}

// A seed is any whole number from 0 to 2^64-1. CLI11 alone reads "-1" into a uint64_t as
// 18446744073709551615, a different image from the one the user asked for, without a word.
CLI::Validator WholeSeed() {
    return CLI::Validator(
        [](std::string& input) -> std::string {
            uint64_t value = 0;
            const char* end = input.data() + input.size();
            const auto [stop, error] = std::from_chars(input.data(), end, value);
            if (error != std::errc() || stop != end) {
                return "Value " + input + " is not a seed: use a whole number from 0 to " +
                       NumberText(std::numeric_limits<uint64_t>::max());
            }
            return std::string();
        },
        "UINT64");
}

template <typename T>
std::string Flag(const settings::Setting<T>& setting) {
    return std::string("--") + setting.flag;
}

// A setting a scene may carry: unset, the scene's value counts, so the help names both.
void AddSceneSetting(CLI::App& cmd, const settings::Setting<int>& setting,
                     std::optional<int>& target) {
    const std::string help = std::string(setting.help) + " (default: the scene's, else " +
                             std::to_string(setting.byDefault) + ")";
    cmd.add_option(Flag(setting), target, help)->check(InRange(setting));
}

template <typename T>
CLI::Option* AddSetting(CLI::App& cmd, const settings::Setting<T>& setting, T& target) {
    return cmd.add_option(Flag(setting), target, setting.help)
        ->capture_default_str()
        ->check(InRange(setting));
}

// --adaptive and the settings it reads, which mean nothing without it (CLI11 then says
// "--noise-threshold requires --adaptive").
void AddAdaptiveFlags(CLI::App& cmd, RenderSettingFlags& flags) {
    CLI::Option* adaptive = cmd.add_flag(std::string("--") + settings::kAdaptive.flag,
                                         flags.adaptive, settings::kAdaptive.help);
    AddSetting(cmd, settings::kNoiseThreshold, flags.noiseThreshold)->needs(adaptive);
    AddSetting(cmd, settings::kMinSpp, flags.minSpp)->needs(adaptive);
    AddSetting(cmd, settings::kMaxSpp, flags.maxSpp)->needs(adaptive);
}

// --crop's syntax; whether the window lies inside the frame waits for the scene's size.
void AddCropFlag(CLI::App& cmd, std::optional<render::CropWindow>& target) {
    cmd.add_option_function<std::string>(
           std::string("--") + settings::kCrop.flag,
           [&target](const std::string& text) {
               const std::optional<std::vector<int>> v = ParseWholeNumbers(text, 4);
               if (v) target = render::CropWindow{(*v)[0], (*v)[1], (*v)[2], (*v)[3]};
           },
           settings::kCrop.help)
        ->type_name("X0,Y0,X1,Y1")
        ->check(CLI::Validator(
            [](std::string& input) -> std::string {
                if (ParseWholeNumbers(input, 4)) return std::string();
                return "Value " + input +
                       " is not X0,Y0,X1,Y1: four whole numbers separated by commas";
            },
            "X0,Y0,X1,Y1"));
}

}  // namespace

std::optional<std::vector<int>> ParseWholeNumbers(std::string_view text, size_t count) {
    std::vector<int> numbers;
    const char* at = text.data();
    const char* end = text.data() + text.size();
    while (numbers.size() < count) {
        int value = 0;
        const auto [stop, error] = std::from_chars(at, end, value);
        if (error != std::errc() || stop == at || value < 0) return std::nullopt;
        numbers.push_back(value);
        at = stop;
        if (numbers.size() < count) {
            if (at == end || *at != ',') return std::nullopt;
            ++at;
        }
    }
    if (at != end) return std::nullopt;
    return numbers;
}

Status CheckMergedSettings(const render::RenderSettings& settings) {
    if (!settings.crop) return Status::Ok();
    Status crop = render::CheckCropWindow(*settings.crop, settings.width, settings.height);
    if (crop.ok()) return crop;
    return Status::Error("--" + std::string(settings::kCrop.flag) + ": " + crop.message());
}

void AddRenderSettingFlags(CLI::App& cmd, RenderSettingFlags& flags) {
    AddSceneSetting(cmd, settings::kSamplesPerAxis, flags.spp);
    AddSceneSetting(cmd, settings::kWidth, flags.width);
    AddSceneSetting(cmd, settings::kHeight, flags.height);
    cmd.add_option(Flag(settings::kSeed), flags.seed, settings::kSeed.help)
        ->capture_default_str()
        ->check(WholeSeed());
    AddSetting(cmd, settings::kTileSize, flags.tile);
    AddSceneSetting(cmd, settings::kMaxDepth, flags.maxDepth);
    AddSceneSetting(cmd, settings::kLightSamples, flags.lightSamples);
    const auto& filters = settings::kFilter.names;
    cmd.add_option(std::string("--") + settings::kFilter.flag, flags.filter, settings::kFilter.help)
        ->capture_default_str()
        ->check(CLI::IsMember({filters[0], filters[1]}));
    AddSetting(cmd, settings::kFilterSigma, flags.sigma);
    AddSetting(cmd, settings::kMinContribution, flags.minContribution);
    AddCropFlag(cmd, flags.crop);
    AddAdaptiveFlags(cmd, flags);
}

render::RenderSettings MergeSettings(const RenderSettingFlags& flags,
                                     const scene::ImageSettings& scene) {
    render::RenderSettings s;  // the table's defaults
    s.width = flags.width.value_or(scene.width.value_or(s.width));
    s.height = flags.height.value_or(scene.height.value_or(s.height));
    s.samplesPerAxis = flags.spp.value_or(scene.samples.value_or(s.samplesPerAxis));
    s.maxDepth = flags.maxDepth.value_or(scene.maxDepth.value_or(s.maxDepth));
    s.lightSamples = flags.lightSamples.value_or(scene.lightSamples.value_or(s.lightSamples));
    s.seed = flags.seed;
    s.tileSize = flags.tile;
    s.filter = flags.filter == settings::kFilter.names[1] ? render::FilterKind::kBox
                                                          : render::FilterKind::kGaussian;
    s.filterSigma = flags.sigma;
    s.minContribution = flags.minContribution;
    s.crop = flags.crop;
    if (flags.adaptive) {
        s.adaptive = render::AdaptiveSampling{flags.noiseThreshold, flags.minSpp, flags.maxSpp};
    }
    return s;
}

}  // namespace rayfarm::cli
