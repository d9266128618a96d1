#include "common/render/settings.h"

#include <sstream>

namespace rayfarm::render {

std::string RenderSettings::Describe() const {
    std::ostringstream out;
    out << width << "x" << height << " spp=" << samplesPerAxis << "x" << samplesPerAxis
        << " seed=" << seed << " max-depth=" << maxDepth << " light-samples=" << lightSamples
        << " filter=" << (filter == FilterKind::kGaussian ? "gaussian" : "box");
    if (filter == FilterKind::kGaussian) out << " sigma=" << filterSigma;
    out << " min-contribution=" << minContribution;
    if (crop) out << " crop=" << crop->ToText();
    if (adaptive) {
        out << " adaptive noise-threshold=" << adaptive->noiseThreshold
            << " min-spp=" << adaptive->minSpp << " max-spp=" << adaptive->maxSpp;
    }
    return out.str();
}

}  // namespace rayfarm::render
