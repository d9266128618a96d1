#include "web/dashboard_assets.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "web/embedded_files.h"

namespace rayfarm::web {
namespace {

const std::filesystem::path kDashboardDir =
    std::filesystem::path(RAYFARM_SOURCE_DIR) / "web" / "dashboard";

std::string ReadFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return bytes.str();
}

// The build embeds every file of the folder, byte for byte: a file added, edited or removed
// after the build would show here (the build regenerates the embedded source when they change).
TEST(DashboardAssets, ServesEveryFileOfTheFolderWithItsBytes) {
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kDashboardDir)) {
        const std::string name = entry.path().filename().string();
        SCOPED_TRACE(name);
        const auto asset = DashboardAsset("/dashboard/" + name);
        ASSERT_TRUE(asset.has_value());
        EXPECT_EQ(asset->bytes, ReadFile(entry.path()));
        EXPECT_EQ(asset->contentType, ContentTypeOf(name));
        ++files;
    }
    EXPECT_EQ(static_cast<size_t>(files), EmbeddedDashboardFiles().size());
    EXPECT_GE(files, 3);  // index.html, dashboard.js, dashboard.css
}

TEST(DashboardAssets, RootIsTheIndexPage) {
    const std::string index = ReadFile(kDashboardDir / "index.html");
    for (const char* path : {"/", "/dashboard/", "/dashboard/index.html"}) {
        SCOPED_TRACE(path);
        const auto asset = DashboardAsset(path);
        ASSERT_TRUE(asset.has_value());
        EXPECT_EQ(asset->bytes, index);
        EXPECT_EQ(asset->contentType, "text/html; charset=utf-8");
    }
}

TEST(DashboardAssets, ContentTypesCarryTheirCharset) {
    EXPECT_EQ(DashboardAsset("/dashboard/dashboard.js")->contentType,
              "text/javascript; charset=utf-8");
    EXPECT_EQ(DashboardAsset("/dashboard/dashboard.css")->contentType, "text/css; charset=utf-8");
    EXPECT_EQ(ContentTypeOf("logo.svg"), "image/svg+xml");
    EXPECT_EQ(ContentTypeOf("shot.png"), "image/png");
    EXPECT_EQ(ContentTypeOf("notes"), "application/octet-stream");
    EXPECT_EQ(ContentTypeOf(".js"), "application/octet-stream");
}

// Nothing but the embedded files: no path reaches the file system or another route.
TEST(DashboardAssets, UnknownPathsAreNotServed) {
    for (const char* path :
         {"", "/index.html", "/dashboard", "/dashboard/missing.js", "/dashboard/../CMakeLists.txt",
          "/dashboard/%2e%2e/web/CMakeLists.txt", "/dashboard//index.html",
          "/dashboard/index.html/", "/dashboard/INDEX.HTML", "/dashboard/index.html?x=1",
          "/api/jobs", "dashboard/index.html", "//"}) {
        SCOPED_TRACE(path);
        EXPECT_FALSE(DashboardAsset(path).has_value());
    }
    // A NUL inside the path does not end the name early.
    EXPECT_FALSE(DashboardAsset(std::string_view("/dashboard/dashboard.js\0x", 25)).has_value());
}

}  // namespace
}  // namespace rayfarm::web
