#include "web/dashboard_assets.h"

#include <array>
#include <utility>

#include "web/embedded_files.h"

namespace rayfarm::web {

namespace {

constexpr std::string_view kPrefix = "/dashboard/";
constexpr std::string_view kIndex = "index.html";

}  // namespace

std::string_view ContentTypeOf(std::string_view fileName) {
    // Each served with its charset: the files are UTF-8, and a browser guessing otherwise
    // would garble the page's non-ASCII glyphs (the arrows and dashes of its labels).
    static constexpr std::array<std::pair<std::string_view, std::string_view>, 5> kTypes = {{
        {".html", "text/html; charset=utf-8"},
        {".js", "text/javascript; charset=utf-8"},
        {".css", "text/css; charset=utf-8"},
        {".svg", "image/svg+xml"},
        {".png", "image/png"},
    }};
    for (const auto& [extension, type] : kTypes) {
        if (fileName.size() > extension.size() && fileName.ends_with(extension)) {
            return type;
        }
    }
    return "application/octet-stream";
}

std::optional<Asset> DashboardAsset(std::string_view path) {
    std::string_view name;
    if (path == "/" || path == kPrefix) {
        name = kIndex;
    } else if (path.starts_with(kPrefix)) {
        name = path.substr(kPrefix.size());
    } else {
        return std::nullopt;
    }
    // A name is compared whole against the embedded ones: nothing is looked up on disk.
    for (const EmbeddedFile& file : EmbeddedDashboardFiles()) {
        if (file.name == name) {
            return Asset{ContentTypeOf(file.name), file.bytes};
        }
    }
    return std::nullopt;
}

}  // namespace rayfarm::web
