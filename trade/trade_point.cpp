#include "trade/trade_point.h"

namespace rayfarm::trade {

std::string ShortLabel(const render::RenderSettings& settings) {
    return std::to_string(settings.samplesPerAxis) + "x" + std::to_string(settings.samplesPerAxis) +
           " L" + std::to_string(settings.lightSamples) + " d" + std::to_string(settings.maxDepth) +
           (settings.filter == render::FilterKind::kBox ? " box" : "");
}

const char* FilterName(render::FilterKind filter) {
    return filter == render::FilterKind::kBox ? "box" : "gaussian";
}

}  // namespace rayfarm::trade
