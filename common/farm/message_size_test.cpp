#include "common/farm/message_size.h"

#include <gtest/gtest.h>

#include <limits>

#include "common/farm/convert.h"
#include "common/render/filter.h"
#include "common/render/test_tile_result.h"
#include "common/render/tile.h"

namespace rayfarm::farm {
namespace {

// The result an honest worker sends for `tileIndex`, with counts as large as they come.
proto::Envelope ResultMessage(const render::RenderSettings& s, int tileIndex) {
    const render::Filter filter(s.filter, s.samplesPerAxis, s.filterSigma);
    const render::FrameLayout layout(s.width, s.height, s.tileSize, filter);
    render::TileResult result =
        render::test::ResultOfShape(layout, tileIndex, Color(0.5f), Color(0.0f));
    const uint64_t most = std::numeric_limits<uint64_t>::max();
    result.rays = {most, most, most, most};
    result.seconds = 1e300;
    proto::Envelope envelope;
    ToProto(result, TileKey{most, tileIndex, std::numeric_limits<int>::max()},
            envelope.mutable_tile_result());
    return envelope;
}

// Too small a cap and the coordinator's socket would drop honest results, a render would
// never finish: every tile's message must fit, for every filter and shape.
TEST(MessageSizeTest, EveryTileResultOfARenderFits) {
    using render::FilterKind;
    for (const FilterKind kind : {FilterKind::kGaussian, FilterKind::kBox}) {
        for (const int tileSize : {1, 5, 16, 32, 100, 256}) {
            render::RenderSettings s;
            s.width = 200;
            s.height = 120;
            s.tileSize = tileSize;
            s.filter = kind;
            const int64_t cap = LargestWorkerMessageBytes(s);
            const render::Filter filter(s.filter, s.samplesPerAxis, s.filterSigma);
            const render::FrameLayout layout(s.width, s.height, s.tileSize, filter);
            for (int t = 0; t < layout.tileCount(); t += 7) {
                EXPECT_LE(int64_t(ResultMessage(s, t).ByteSizeLong()), cap)
                    << "tile " << t << " of " << tileSize << " px";
            }
        }
    }
}

// The point of the cap: a default render's coordinator reads frames of tens of kilobytes, not
// the gigabyte a scene bundle may take.
TEST(MessageSizeTest, ADefaultRenderCapsFramesAtAFewHundredKilobytes) {
    const render::RenderSettings s;  // 32 px tiles
    EXPECT_LT(LargestWorkerMessageBytes(s), int64_t(256) << 10);
    EXPECT_GT(LargestWorkerMessageBytes(s), int64_t(32 * 32 * 12));
}

}  // namespace
}  // namespace rayfarm::farm
