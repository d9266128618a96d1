#include "trade/trade_point.h"

#include "trade/format_number.h"

namespace rayfarm::trade {

std::string ShortLabel(const render::RenderSettings& settings) {
    return std::to_string(settings.samplesPerAxis) + "x" + std::to_string(settings.samplesPerAxis) +
           " L" + std::to_string(settings.lightSamples) + " d" + std::to_string(settings.maxDepth) +
           (settings.filter == render::FilterKind::kBox ? " box" : "") +
           (settings.adaptive ? " adaptive " + FormatNumber("%g", settings.adaptive->noiseThreshold)
                              : "");
}

double SamplesPerPixel(const TradePoint& point) {
    const render::RenderSettings& s = point.settings;
    if (!s.adaptive || point.cameraRays == 0) return double(s.samplesPerAxis * s.samplesPerAxis);
    return double(point.cameraRays) / (double(s.width) * double(s.height));
}

const char* FilterName(render::FilterKind filter) {
    return filter == render::FilterKind::kBox ? "box" : "gaussian";
}

}  // namespace rayfarm::trade
