#pragma once

#include "common/image/image.h"
#include "common/render/settings.h"
#include "service/job_store.h"

namespace rayfarm::api {

// A job's image from the tiles the store recorded for it, and nothing else: the preview and
// the final image need nothing of the service's loop, and survive its restarts. Each tile's
// bytes are a proto::TileResult (farm::FromProto checks them; the Assembler their shape).

// Linear grey where no tile has arrived yet, as the farm's --preview shows it.
inline constexpr float kPreviewPendingGrey = 0.5f;

// The tiles recorded so far; pending pixels grey. Errors: the store failed, or a recorded
// tile does not decode or fit the settings' layout (the message names the tile).
Expected<image::Image> AssemblePreview(service::JobStore& store, service::JobId id,
                                       const render::RenderSettings& settings);
// The finished frame, bit for bit the single-process image. Errors as AssemblePreview's, and
// when a tile of the layout is not recorded.
Expected<image::Image> AssembleFinalImage(service::JobStore& store, service::JobId id,
                                          const render::RenderSettings& settings);

}  // namespace rayfarm::api
