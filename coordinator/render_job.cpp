#include "coordinator/render_job.h"

#include <chrono>
#include <random>
#include <utility>

#include "common/farm/convert.h"
#include "common/render/tile_order.h"
#include "common/scene/load_scene.h"

namespace rayfarm::coordinator {

RenderJob::RenderJob(std::shared_ptr<const farm::SceneBundle> sharedBundle,
                     const render::RenderSettings& jobSettings, uint64_t id, JobBoard& board,
                     const TileBookRules& rules, int priority)
    : bundleOwner(std::move(sharedBundle)),
      bundle(*bundleOwner),
      settings(jobSettings),
      renderId(id),
      filter(jobSettings.filter, jobSettings.samplesPerAxis, jobSettings.filterSigma),
      layout(jobSettings, filter),
      // Only verification takes tiles back out (a liar's); without it the assembler drops
      // each band pixel's partials once it is finished.
      assembler(layout, filter,
                rules.verifyFraction > 0 ? render::Assembler::Removal::kAllowed
                                         : render::Assembler::Removal::kNever),
      book(board.Add(id, layout.tileCount(), rules, priority)),
      ownRenderer(bundle, jobSettings) {
    book.SetDealOrder(render::SpreadTileOrder(layout.tilesX(), layout.tilesY()));
}

uint64_t NewRenderId() {
    std::random_device random;
    return (uint64_t(random()) << 32) ^ uint64_t(random()) ^
           uint64_t(std::chrono::steady_clock::now().time_since_epoch().count());
}

Status Prepare(RenderJob& job, std::optional<size_t> knownLights) {
    job.bundleHash = farm::BundleHash(job.bundle);
    farm::ToProto(job.bundle, job.bundleHash, job.bundleMessage.mutable_bundle());
    farm::ToProto(job.settings, &job.settingsMessage);
    if (!knownLights) {
        scene::MemoryFileSource files(job.bundle.files);
        Expected<scene::Scene> scene =
            scene::LoadScene(job.bundle.mainFile, job.bundle.format, files);
        if (!scene.ok()) {
            return Status::Error("farm: the coordinator cannot load the scene from its bundle: " +
                                 scene.status().message());
        }
        knownLights = scene->lights.size();
    }
    job.sceneLights = *knownLights;
    job.resultCheck.emplace(job.layout, job.settings, job.sceneLights);
    return Status::Ok();
}

}  // namespace rayfarm::coordinator
