#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

// The one table of render settings: for each, how the command line, a scene file and the farm
// protocol name it, its default, the values it may take and its help text. The command line's
// range checks, the SDL image block's and the wire check on an arriving RenderSettings all read
// these limits, so a value one of them accepts the others accept too (cli/setting_flags_test.cpp
// holds them to it). render::RenderSettings takes its defaults from here.
//
// Why these limits (each the widest one already accepted by the command line, where renders
// are asked for, unless a reason below says otherwise):
// - width, height 1..16384: the command line's and the SDL's; it keeps a frame within 2^28
//   pixels (3 GiB of colours), the wire's old budget, so a hostile job cannot ask for more.
// - samples per axis 1..64: already the same everywhere (4,096 camera samples per pixel).
// - max depth 0..64: 0 is a tested black image (no eye ray) that the command line and the wire
//   took; 64 bounces is beyond any visible difference and bounds the per-depth shadow cache.
// - light samples 1..256: the command line's; the SDL's 64 was needlessly tighter, and the
//   wire's 4,096 (and its 0, which the tracer reads as 1) allowed what no front end can ask.
// - filter sigma 0.05..4 pixels and min contribution 0..1: the command line's; the wire
//   accepted any positive sigma and any non-negative weight.
// - tile 1..4096 pixels: the command line's; the wire's 65,536 served nothing.
// - crop: at least one pixel, inside the frame (render::CheckCropWindow): the command line
//   checks it once the scene has said the frame's size, the wire against the message's own.
// - adaptive sampling (render/adaptive_sampling.h), only read when it is switched on: a noise
//   threshold 0..1 (linear RGB, where 1 is the brightest value the image writes; 0 always takes
//   the most), and 1..4096 camera samples per pixel at least and at most, the 64x64 the
//   uniform grid is limited to, so an adaptive pixel never costs more than a uniform one can.
namespace rayfarm::settings {

// One numeric setting. Limits are inclusive.
template <typename T>
struct Setting {
    const char* flag;       // on the command line, after "--"
    const char* sceneKey;   // in an SDL image block; nullptr where a scene cannot set it
    const char* wireField;  // the field of proto RenderSettings
    T byDefault;
    T min;
    T max;
    const char* help;

    // False for NaN too, so a float setting never takes one.
    constexpr bool Admits(T value) const { return value >= min && value <= max; }
};

// A setting that names one of a fixed list of choices; the list's order is the enum's.
struct Choice {
    const char* flag;
    const char* wireField;
    std::array<const char*, 2> names;
    const char* byDefault;
    const char* help;
};

inline constexpr Setting<int> kWidth{
    "width", "width", "width", 640, 1, 16384, "image width in pixels"};
inline constexpr Setting<int> kHeight{
    "height", "height", "height", 480, 1, 16384, "image height in pixels"};
inline constexpr Setting<int> kSamplesPerAxis{"spp",
                                              "samples",
                                              "samples_per_axis",
                                              4,
                                              1,
                                              64,
                                              "N for an NxN jittered grid of samples per pixel"};
inline constexpr Setting<int> kMaxDepth{"max-depth",
                                        "max_depth",
                                        "max_depth",
                                        8,
                                        0,
                                        64,
                                        "longest ray tree, the eye ray being depth 1; 0 renders "
                                        "black"};
inline constexpr Setting<int> kLightSamples{
    "light-samples",
    "light_samples",
    "light_samples",
    1,
    1,
    256,
    "stratified shadow rays per spherical light per sample"};
inline constexpr Setting<uint64_t> kSeed{"seed",
                                         nullptr,
                                         "seed",
                                         0,
                                         0,
                                         std::numeric_limits<uint64_t>::max(),
                                         "root of every random number"};
inline constexpr Setting<int> kTileSize{
    "tile", nullptr, "tile_size", 32, 1, 4096, "tile side in pixels (never changes the image)"};
inline constexpr Setting<float> kFilterSigma{"sigma",
                                             nullptr,
                                             "filter_sigma",
                                             0.5f,
                                             0.05f,
                                             4.0f,
                                             "Gaussian filter standard deviation in pixels"};
inline constexpr Setting<float> kMinContribution{
    "min-contribution",
    nullptr,
    "min_contribution",
    1.0f / 512.0f,
    0.0f,
    1.0f,
    "skip reflection/refraction rays whose weight is below this"};
inline constexpr Choice kFilter{"filter",
                                "filter",
                                {"gaussian", "box"},
                                "gaussian",
                                "reconstruction filter: gaussian (2-pixel support) or box"};

// A switch: off unless given. Its wire field is a message, absent when off.
struct Switch {
    const char* flag;
    const char* wireField;
    const char* help;
};

inline constexpr Switch kAdaptive{"adaptive", "adaptive",
                                  "adaptive sampling: after the NxN grid, a pixel takes further "
                                  "NxN grids while its own noise estimate is above "
                                  "--noise-threshold"};
inline constexpr Setting<float> kNoiseThreshold{
    "noise-threshold",
    nullptr,
    "noise_threshold",
    0.004f,
    0.0f,
    1.0f,
    "with --adaptive: a pixel stops once the standard error of its mean (linear RGB, largest "
    "channel) is at most this"};
inline constexpr Setting<int> kMinSpp{"min-spp",
                                      nullptr,
                                      "min_spp",
                                      8,
                                      1,
                                      4096,
                                      "with --adaptive: camera samples every pixel takes, in "
                                      "whole NxN grids and never fewer than two grids"};
inline constexpr Setting<int> kMaxSpp{"max-spp",
                                      nullptr,
                                      "max_spp",
                                      256,
                                      1,
                                      4096,
                                      "with --adaptive: camera samples no pixel goes beyond, in "
                                      "whole NxN grids and never fewer than --min-spp takes"};

// A window of the frame's pixels, four whole numbers X0,Y0,X1,Y1 with X1 and Y1 exclusive;
// its limits are the frame's, so they are checked once the frame's size is known. Unset, the
// whole frame is rendered; a scene cannot set it.
struct Window {
    const char* flag;
    const char* wireField;
    const char* help;
};

inline constexpr Window kCrop{"crop", "crop",
                              "render only the pixels X0,Y0 to X1,Y1 of the frame (X1 and Y1 "
                              "exclusive); each keeps the bytes it has in the whole frame"};

// The integer settings, for code and tests that treat them all alike.
inline constexpr std::array<const Setting<int>*, 6> kIntegerSettings{
    &kWidth, &kHeight, &kSamplesPerAxis, &kMaxDepth, &kLightSamples, &kTileSize};
inline constexpr std::array<const Setting<float>*, 2> kFloatSettings{&kFilterSigma,
                                                                     &kMinContribution};
// Those read only under kAdaptive; their wire fields are in its message.
inline constexpr std::array<const Setting<int>*, 2> kAdaptiveIntegerSettings{&kMinSpp, &kMaxSpp};

}  // namespace rayfarm::settings
