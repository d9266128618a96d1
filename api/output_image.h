#pragma once

#include <string>
#include <string_view>

#include "common/image/image.h"
#include "common/render/settings.h"
#include "common/util/status.h"

namespace rayfarm::api {

// The image file `rayfarm render` writes, so that the service's final image (and so what
// `rayfarm wait` writes) is the same bytes for the same scene, settings and format.

// The write options of a render's output: the transfer for 8/16-bit formats, and as metadata
// the scene as named (`scene`), the settings' summary and this build.
image::WriteOptions RenderOutputOptions(const std::string& scene,
                                        const render::RenderSettings& settings,
                                        image::Transfer transfer);

// The image formats an output may take, by extension with its dot, lower case (".png", ".exr").
bool IsKnownImageExtension(std::string_view extension);
// "image/png" and the like; "application/octet-stream" for the rest.
std::string_view ImageContentType(std::string_view extension);

// The bytes WriteImage would put in a file ending in `extension`: written to a private
// temporary folder and read back (the image writers write files). Errors: an unknown
// extension, or the writer's message.
Expected<std::string> EncodeImage(const image::Image& image, std::string_view extension,
                                  const image::WriteOptions& options);

}  // namespace rayfarm::api
