#include "web_assets.hpp"

namespace d2m::serve {

const std::vector<WebAsset>& web_assets() {
  static const std::vector<WebAsset> assets = {
#include "web_assets.inc"
  };
  return assets;
}

}  // namespace d2m::serve
