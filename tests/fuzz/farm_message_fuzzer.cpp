// libFuzzer target: arbitrary bytes as one farm frame, taken through the decoding and checks a
// coordinator and a worker apply before anything reaches the image or the renderer:
//   a TileResult  -> farm::FromProto -> Assembler::Add against a fixed layout (the coordinator);
//   a TileJob     -> the key's and the settings' FromProto -> the frame layout and the
//                    tile-index check (the worker, before it renders);
//   a Bundle      -> farm::FromProto -> LoadScene over the bundle's files (the worker).
// A decoded tile, job or bundle must then hold what the code after the checks assumes.
#include <cstddef>
#include <cstdint>
#include <string>

#include <google/protobuf/stubs/logging.h>

#include "common/farm/bundle.h"
#include "common/farm/convert.h"
#include "common/farm/tile_key.h"
#include "common/net/framing.h"
#include "common/render/assembler.h"
#include "common/render/filter.h"
#include "common/render/settings.h"
#include "common/render/tile.h"
#include "common/scene/file_source.h"
#include "common/scene/load_scene.h"
#include "proto/rayfarm.pb.h"
#include "tests/fuzz/scene_invariants.h"

namespace {

using namespace rayfarm;

render::Filter FilterOf(const render::RenderSettings& s) {
    return render::Filter(s.filter, s.samplesPerAxis, s.filterSigma);
}

// The coordinator's side: a small render of several tiles, some with band pixels.
void CheckResult(const proto::TileResult& message) {
    render::RenderSettings settings;
    settings.width = 40;
    settings.height = 24;
    settings.samplesPerAxis = 2;
    settings.tileSize = 16;
    const render::Filter filter = FilterOf(settings);
    const render::FrameLayout layout(settings.width, settings.height, settings.tileSize, filter);
    Expected<render::TileResult> result = farm::FromProto(message);
    if (!result.ok()) return;
    render::Assembler assembler(layout, filter);
    bool accepted = false;
    if (!assembler.Add(*result, &accepted).ok()) return;
    fuzz::Require(accepted && assembler.tilesDone() == 1, "an accepted tile is counted");
}

// The worker's side of a job, short of rendering it.
void CheckJob(const proto::TileJob& job) {
    const farm::TileKey key = farm::FromProto(job.key());
    (void)farm::Describe(key);  // every log line of the job names it
    Expected<render::RenderSettings> settings = farm::FromProto(job.settings());
    if (!settings.ok()) return;
    const render::FrameLayout layout(settings->width, settings->height, settings->tileSize,
                                     FilterOf(*settings));
    fuzz::Require(layout.tileCount() >= 1, "a valid job's frame has tiles");
    const int index = key.tileIndex;
    if (index < 0 || index >= layout.tileCount()) return;  // refused by the worker
    const render::TileRect rect = layout.Tile(index);
    fuzz::Require(0 <= rect.x0 && rect.x0 < rect.x1 && rect.x1 <= settings->width && 0 <= rect.y0 &&
                      rect.y0 < rect.y1 && rect.y1 <= settings->height,
                  "a tile lies inside its frame");
}

// The worker's side of a bundle. A hostile coordinator announces the true hash, which the
// fuzzer cannot compute, so it is filled in here; the hash check itself is reached too.
void CheckBundle(const proto::Bundle& message, bool announceTrueHash) {
    proto::Bundle bundle = message;
    if (announceTrueHash) {
        farm::SceneBundle announced;
        announced.mainFile = bundle.main_file();
        announced.format = bundle.format() == proto::SCENE_NFF ? scene::SceneFormat::kNff
                                                               : scene::SceneFormat::kSdl;
        for (const proto::BundleFile& file : bundle.files()) {
            announced.files.emplace(file.name(), file.content());
        }
        bundle.set_hash(farm::BundleHash(announced));
    }
    Expected<farm::SceneBundle> decoded = farm::FromProto(bundle);
    if (!decoded.ok()) return;
    scene::MemoryFileSource files(decoded->files);
    Expected<scene::Scene> scene = scene::LoadScene(decoded->mainFile, decoded->format, files);
    if (scene.ok()) fuzz::RequireValidScene(*scene);
}

}  // namespace

// protobuf logs every string field that is not UTF-8; at thousands of inputs a second that
// log is most of the run, and the parse result already says what the service would do.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
    google::protobuf::SetLogHandler(
        [](google::protobuf::LogLevel, const char*, int, const std::string&) {});
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    proto::Envelope envelope;
    if (!envelope.ParseFromArray(data, int(size))) return 0;  // framing.cpp's answer: malformed
    (void)net::BodyName(envelope);
    switch (envelope.body_case()) {
        case proto::Envelope::kTileResult:
            CheckResult(envelope.tile_result());
            break;
        case proto::Envelope::kTileJob:
            CheckJob(envelope.tile_job());
            break;
        case proto::Envelope::kBundle:
            // The parity of the size decides, so the same bytes always take the same path.
            CheckBundle(envelope.bundle(), size % 2 == 0);
            break;
        default:
            break;  // the other bodies carry ids and numbers that are only compared
    }
    return 0;
}
