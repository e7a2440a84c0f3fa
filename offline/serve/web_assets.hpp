#pragma once
// The web page (viewer/web), compiled into d2m so that `d2m serve` needs no install path.
#include <string_view>
#include <vector>

namespace d2m::serve {

struct WebAsset {
  std::string_view path;  // "/index.html", "/app.js", ...
  std::string_view body;
};

const std::vector<WebAsset>& web_assets();

}  // namespace d2m::serve
