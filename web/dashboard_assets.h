#pragma once

#include <optional>
#include <string_view>

namespace rayfarm::web {

// The dashboard's files (web/dashboard/), embedded in the program at build time and served by
// the HTTP API at `GET /` and `GET /dashboard/...`: the page needs no build step and loads
// nothing from outside the service (no CDN, no web fonts).

struct Asset {
    std::string_view contentType;  // the Content-Type header to send, charset included
    std::string_view bytes;        // the file's bytes, valid for the life of the program
};

// The asset a request path names: "/" (and "/dashboard/") is index.html, "/dashboard/NAME"
// the file NAME of web/dashboard/. The path is the request's, without its query string. None
// for any other path (the caller answers 404): only the embedded files are ever served, so no
// path, however written ("..", "%2e", a second slash), can reach the file system.
std::optional<Asset> DashboardAsset(std::string_view path);

// The Content-Type of a file name by its extension (".html", ".js", ".css", ".svg", ".png");
// "application/octet-stream" for any other.
std::string_view ContentTypeOf(std::string_view fileName);

}  // namespace rayfarm::web
