#include "common/farm/convert.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <sstream>

#include "common/settings/setting_table.h"

namespace rayfarm::farm {
namespace {

static_assert(sizeof(Color) == 3 * sizeof(float), "Color must be three packed floats");
static_assert(sizeof(float) == sizeof(uint32_t));

// A job may ask for exactly what the command line and a scene file may: the limits are the
// one table's (common/settings/setting_table.h), whose largest frame also keeps a corrupted or
// hostile message from making a worker allocate more than 2^28 pixels.
static_assert(int64_t(settings::kWidth.max) * settings::kHeight.max <= int64_t(1) << 28);

template <typename T>
Status CheckSetting(const settings::Setting<T>& setting, T value) {
    if (setting.Admits(value)) return Status::Ok();
    std::ostringstream out;
    out << "render settings: " << setting.wireField << " = " << value << " is out of range ["
        << setting.min << ", " << setting.max << "]";
    return Status::Error(out.str());
}

// Floats compared by their bits, as SameSettings compares the others.
bool SameAdaptive(const std::optional<render::AdaptiveSampling>& a,
                  const std::optional<render::AdaptiveSampling>& b) {
    if (!a || !b) return !a && !b;
    return std::bit_cast<uint32_t>(a->noiseThreshold) ==
               std::bit_cast<uint32_t>(b->noiseThreshold) &&
           a->minSpp == b->minSpp && a->maxSpp == b->maxSpp;
}

}  // namespace

void ToProto(const render::RenderSettings& s, proto::RenderSettings* out) {
    out->set_width(s.width);
    out->set_height(s.height);
    out->set_samples_per_axis(s.samplesPerAxis);
    out->set_seed(s.seed);
    out->set_max_depth(s.maxDepth);
    out->set_light_samples(s.lightSamples);
    out->set_filter(s.filter == render::FilterKind::kBox ? proto::FILTER_BOX
                                                         : proto::FILTER_GAUSSIAN);
    out->set_filter_sigma(s.filterSigma);
    out->set_min_contribution(s.minContribution);
    out->set_tile_size(s.tileSize);
    // Left absent without a crop, so that a whole frame's message, and the journal header
    // made from it, keep the bytes they had before crops existed.
    if (s.crop) {
        proto::CropWindow* crop = out->mutable_crop();
        crop->set_x0(s.crop->x0);
        crop->set_y0(s.crop->y0);
        crop->set_x1(s.crop->x1);
        crop->set_y1(s.crop->y1);
    }
    // Absent when off, as the crop, for the same reason.
    if (s.adaptive) {
        proto::AdaptiveSampling* adaptive = out->mutable_adaptive();
        adaptive->set_noise_threshold(s.adaptive->noiseThreshold);
        adaptive->set_min_spp(s.adaptive->minSpp);
        adaptive->set_max_spp(s.adaptive->maxSpp);
    }
}

Expected<render::RenderSettings> FromProto(const proto::RenderSettings& in) {
    RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kWidth, in.width()));
    RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kHeight, in.height()));
    RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kSamplesPerAxis, in.samples_per_axis()));
    RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kMaxDepth, in.max_depth()));
    RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kLightSamples, in.light_samples()));
    if (in.filter() != proto::FILTER_GAUSSIAN && in.filter() != proto::FILTER_BOX) {
        return Status::Error("render settings: filter = " + std::to_string(in.filter()) +
                             " is not a known filter");
    }
    // Checked for the box filter too, which ignores it: the command line never sends another.
    RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kFilterSigma, in.filter_sigma()));
    RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kMinContribution, in.min_contribution()));
    RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kTileSize, in.tile_size()));
    render::RenderSettings s;
    s.width = in.width();
    s.height = in.height();
    s.samplesPerAxis = in.samples_per_axis();
    s.seed = in.seed();
    s.maxDepth = in.max_depth();
    s.lightSamples = in.light_samples();
    s.filter =
        in.filter() == proto::FILTER_BOX ? render::FilterKind::kBox : render::FilterKind::kGaussian;
    s.filterSigma = in.filter_sigma();
    s.minContribution = in.min_contribution();
    s.tileSize = in.tile_size();
    if (in.has_crop()) {
        const render::CropWindow crop{in.crop().x0(), in.crop().y0(), in.crop().x1(),
                                      in.crop().y1()};
        if (Status checked = render::CheckCropWindow(crop, s.width, s.height); !checked.ok()) {
            return Status::Error("render settings: " + checked.message());
        }
        s.crop = crop;
    }
    if (in.has_adaptive()) {
        const proto::AdaptiveSampling& a = in.adaptive();
        RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kNoiseThreshold, a.noise_threshold()));
        RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kMinSpp, a.min_spp()));
        RAYFARM_RETURN_IF_ERROR(CheckSetting(settings::kMaxSpp, a.max_spp()));
        s.adaptive = render::AdaptiveSampling{a.noise_threshold(), a.min_spp(), a.max_spp()};
    }
    return s;
}

bool SameSettings(const render::RenderSettings& a, const render::RenderSettings& b) {
    return a.width == b.width && a.height == b.height && a.samplesPerAxis == b.samplesPerAxis &&
           a.seed == b.seed && a.maxDepth == b.maxDepth && a.lightSamples == b.lightSamples &&
           a.filter == b.filter &&
           std::bit_cast<uint32_t>(a.filterSigma) == std::bit_cast<uint32_t>(b.filterSigma) &&
           std::bit_cast<uint32_t>(a.minContribution) ==
               std::bit_cast<uint32_t>(b.minContribution) &&
           a.tileSize == b.tileSize && a.crop == b.crop && SameAdaptive(a.adaptive, b.adaptive);
}

void ToProto(const render::RayCounts& rays, proto::RayCounts* out) {
    out->set_camera(rays.camera);
    out->set_shadow(rays.shadow);
    out->set_reflection(rays.reflection);
    out->set_refraction(rays.refraction);
}

render::RayCounts FromProto(const proto::RayCounts& in) {
    render::RayCounts rays;
    rays.camera = in.camera();
    rays.shadow = in.shadow();
    rays.reflection = in.reflection();
    rays.refraction = in.refraction();
    return rays;
}

std::string PackColors(const std::vector<Color>& colors) {
    std::string bytes(colors.size() * sizeof(Color), '\0');
    if (colors.empty()) return bytes;
    if constexpr (std::endian::native == std::endian::little) {
        std::memcpy(bytes.data(), colors.data(), bytes.size());
    } else {
        char* out = bytes.data();
        for (const Color& c : colors) {
            for (int k = 0; k < 3; ++k) {
                uint32_t bits = std::bit_cast<uint32_t>(c[k]);
                for (int i = 0; i < 4; ++i) *out++ = char((bits >> (8 * i)) & 0xff);
            }
        }
    }
    return bytes;
}

Status UnpackColors(const std::string& bytes, std::vector<Color>* out) {
    if (bytes.size() % sizeof(Color) != 0) {
        return Status::Error("colour payload of " + std::to_string(bytes.size()) +
                             " bytes is not a whole number of RGB float triples");
    }
    out->resize(bytes.size() / sizeof(Color));
    if (out->empty()) return Status::Ok();
    if constexpr (std::endian::native == std::endian::little) {
        std::memcpy(out->data(), bytes.data(), bytes.size());
    } else {
        const auto* in = reinterpret_cast<const unsigned char*>(bytes.data());
        for (Color& c : *out) {
            for (int k = 0; k < 3; ++k) {
                uint32_t bits = 0;
                for (int i = 0; i < 4; ++i) bits |= uint32_t(*in++) << (8 * i);
                c[k] = std::bit_cast<float>(bits);
            }
        }
    }
    return Status::Ok();
}

void ToProto(const render::TileResult& result, const TileKey& key, proto::TileResult* out) {
    ToProto(key, out->mutable_key());
    out->set_x0(result.rect.x0);
    out->set_y0(result.rect.y0);
    out->set_x1(result.rect.x1);
    out->set_y1(result.rect.y1);
    out->set_interior_pixels(PackColors(result.interiorPixels));
    out->set_border_partials(PackColors(result.borderPartials));
    ToProto(result.rays, out->mutable_rays());
    out->set_seconds(result.seconds);
}

Expected<render::TileResult> FromProto(const proto::TileResult& in) {
    render::TileResult result;
    result.tileIndex = in.key().tile_index();
    result.rect = render::TileRect{in.x0(), in.y0(), in.x1(), in.y1()};
    Status status = UnpackColors(in.interior_pixels(), &result.interiorPixels);
    if (!status.ok()) return Status::Error("interior pixels: " + status.message());
    status = UnpackColors(in.border_partials(), &result.borderPartials);
    if (!status.ok()) return Status::Error("border partials: " + status.message());
    result.rays = FromProto(in.rays());
    result.seconds = in.seconds();
    return result;
}

void ToProto(const SceneBundle& bundle, const std::string& hash, proto::Bundle* out) {
    out->set_hash(hash);
    out->set_main_file(bundle.mainFile);
    out->set_format(bundle.format == scene::SceneFormat::kNff ? proto::SCENE_NFF
                                                              : proto::SCENE_SDL);
    for (const auto& [name, bytes] : bundle.files) {
        proto::BundleFile* file = out->add_files();
        file->set_name(name);
        file->set_content(bytes);
    }
}

Expected<SceneBundle> FromProto(const proto::Bundle& in) {
    SceneBundle bundle;
    bundle.mainFile = in.main_file();
    if (in.format() != proto::SCENE_SDL && in.format() != proto::SCENE_NFF) {
        return Status::Error("scene bundle " + in.hash() + ": unknown scene format " +
                             std::to_string(in.format()));
    }
    bundle.format =
        in.format() == proto::SCENE_NFF ? scene::SceneFormat::kNff : scene::SceneFormat::kSdl;
    for (const proto::BundleFile& file : in.files()) {
        if (!bundle.files.emplace(file.name(), file.content()).second) {
            return Status::Error("scene bundle " + in.hash() + ": file " + file.name() +
                                 " appears twice");
        }
    }
    if (bundle.files.count(bundle.mainFile) == 0) {
        return Status::Error("scene bundle " + in.hash() + ": main file " + bundle.mainFile +
                             " is not in the bundle");
    }
    const std::string hash = BundleHash(bundle);
    if (hash != in.hash()) {
        return Status::Error("scene bundle announced as " + in.hash() + " hashes to " + hash);
    }
    return bundle;
}

}  // namespace rayfarm::farm
