#pragma once

#include <span>
#include <string_view>

namespace rayfarm::web {

// One file of web/dashboard/, as the build embedded it (web/embed_assets.cmake).
struct EmbeddedFile {
    std::string_view name;   // its name in web/dashboard/, e.g. "dashboard.js"
    std::string_view bytes;  // its exact bytes
};

// Every embedded file, in the order web/CMakeLists.txt lists them. Defined in the source the
// build generates; dashboard_assets.h is the interface to use.
std::span<const EmbeddedFile> EmbeddedDashboardFiles();

}  // namespace rayfarm::web
