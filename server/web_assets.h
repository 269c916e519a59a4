#pragma once
// The page's files (server/web/*), embedded at build time by
// tools/embed_assets.cmake: the server reads no file to serve the page.
#include <cstddef>
#include <string>

namespace gridlight::server {

struct WebAsset {
  const char* path;  // "/index.html"
  const char* mime;
  const char* data;
  size_t size;
};

// The asset at an exact request path, or nullptr.
const WebAsset* find_web_asset(const std::string& path);

}  // namespace gridlight::server
