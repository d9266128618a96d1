#include "api/job_image.h"

#include <string>

#include "common/farm/convert.h"
#include "common/render/assembler.h"
#include "common/render/filter.h"
#include "common/render/tile.h"
#include "proto/rayfarm.pb.h"

namespace rayfarm::api {
namespace {

// Feeds every recorded tile of the job to `assembler`.
Status AddRecordedTiles(service::JobStore& store, service::JobId id, render::Assembler& assembler) {
    return store.ForEachTile(id, [&](const service::AcceptedTile& tile) -> Status {
        const std::string where =
            "job " + std::to_string(id) + " tile " + std::to_string(tile.index) + ": ";
        proto::TileResult wire;
        if (!wire.ParseFromString(tile.result)) {
            return Status::Error(where + "the recorded result is not a TileResult message");
        }
        Expected<render::TileResult> result = farm::FromProto(wire);
        if (!result.ok()) return Status::Error(where + result.status().message());
        if (result->tileIndex != tile.index) {
            return Status::Error(where + "the recorded result is of tile " +
                                 std::to_string(result->tileIndex));
        }
        Status added = assembler.Add(*result);
        if (!added.ok()) return Status::Error(where + added.message());
        return Status::Ok();
    });
}

}  // namespace

Expected<image::Image> AssemblePreview(service::JobStore& store, service::JobId id,
                                       const render::RenderSettings& settings) {
    const render::Filter filter(settings.filter, settings.samplesPerAxis, settings.filterSigma);
    const render::FrameLayout layout(settings, filter);
    render::Assembler assembler(layout, filter);
    RAYFARM_RETURN_IF_ERROR(AddRecordedTiles(store, id, assembler));
    return assembler.Preview(Color(kPreviewPendingGrey));
}

Expected<image::Image> AssembleFinalImage(service::JobStore& store, service::JobId id,
                                          const render::RenderSettings& settings) {
    const render::Filter filter(settings.filter, settings.samplesPerAxis, settings.filterSigma);
    const render::FrameLayout layout(settings, filter);
    render::Assembler assembler(layout, filter);
    RAYFARM_RETURN_IF_ERROR(AddRecordedTiles(store, id, assembler));
    if (!assembler.Complete()) {
        return Status::Error("job " + std::to_string(id) + " has " +
                             std::to_string(assembler.tilesDone()) + " of its " +
                             std::to_string(assembler.tileCount()) + " tiles recorded");
    }
    return assembler.Finish();
}

}  // namespace rayfarm::api
