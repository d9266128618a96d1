#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/farm/bundle.h"
#include "common/farm/result_check.h"
#include "common/farm/tile_key.h"
#include "common/render/assembler.h"
#include "common/render/filter.h"
#include "common/render/settings.h"
#include "common/util/stopwatch.h"
#include "coordinator/job_board.h"
#include "coordinator/journal.h"
#include "coordinator/own_renderer.h"
#include "proto/rayfarm.pb.h"
#include "service/job_store.h"

namespace rayfarm::coordinator {

// One render the broker runs, with everything that belongs to it rather than to the farm: its
// scene and settings as the workers get them, its image, what its results are checked
// against, the results verification holds back, the coordinator's own renders of its tiles,
// and where its accepted tiles are kept (a journal for `rayfarm render`, the service's store
// for `rayfarm serve`). Its tile states are its TileBook on the board.
struct RenderJob {
    // Registers the render with `board` (its book). The bundle is shared: `rayfarm render`
    // lends its own (shared_ptr with no deleter), the service's loop owns what it loaded.
    RenderJob(std::shared_ptr<const farm::SceneBundle> bundle,
              const render::RenderSettings& settings, uint64_t renderId, JobBoard& board,
              const TileBookRules& rules, int priority);
    RenderJob(const RenderJob&) = delete;
    RenderJob& operator=(const RenderJob&) = delete;

    std::string Short() const { return farm::ShortRenderId(renderId); }

    const std::shared_ptr<const farm::SceneBundle> bundleOwner;
    const farm::SceneBundle& bundle;
    const render::RenderSettings settings;
    const uint64_t renderId;
    render::Filter filter;
    render::FrameLayout layout;
    render::Assembler assembler;
    TileBook& book;
    std::optional<farm::ResultCheck> resultCheck;  // set by Prepare()
    size_t sceneLights = 0;                        // set by Prepare()
    std::string bundleHash;
    proto::Envelope bundleMessage;
    proto::RenderSettings settingsMessage;

    // Verification: results held until a second opinion agrees, by tile (TileBook kHold),
    // with the check that disagreed while the coordinator renders the tile itself.
    struct HeldResult {
        farm::TileKey key;
        render::TileResult claim;
        std::optional<render::TileResult> check;
    };
    std::map<int, HeldResult> held;
    OwnRenderer ownRenderer;

    // Where accepted tiles go besides the image: at most one of the two.
    std::optional<JournalWriter> journal;                        // `rayfarm render --journal`
    std::optional<service::JobId> serviceJob;                    // `rayfarm serve`
    service::JobState storedState = service::JobState::kQueued;  // as last read or written
    int64_t storedPriority = 0;
    int tilesReused = 0;  // from the journal or the store
    // The service's figures of this run: tiles by worker id, and their rays.
    std::map<std::string, int64_t> tilesByWorker;
    uint64_t rays = 0;

    // Workers that said they cannot load this scene, and what they said.
    std::vector<std::string> bundleErrorPeers;
    std::vector<std::string> blockReasons;
    util::Stopwatch clock;  // since the broker took the job on
};

// A render id no earlier render of this or another coordinator is likely to have had: a late
// answer to a render that ended must not pass for one of the next (every TileKey carries it).
uint64_t NewRenderId();

// Builds the messages every worker gets and what its results are checked against, from the
// bundle: parsed here once, unless `knownLights` says what the parse would (the service's
// loop knows that of a bundle it has parsed before: ParsedBundles). Errors: a bundle that
// does not parse.
Status Prepare(RenderJob& job, std::optional<size_t> knownLights = std::nullopt);

}  // namespace rayfarm::coordinator
