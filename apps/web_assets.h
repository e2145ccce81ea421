#pragma once
// The browser viewer's files (apps/web/), built into the program by apps/web/embed.cmake so
// `habanero serve` needs nothing beside it and the page nothing from the network.
#include <string>
#include <vector>

namespace habanero::app {

struct WebAsset {
  std::string path;  // "/index.html", "/app.js", ...
  std::string type;  // its Content-Type
  std::string content;
};

const std::vector<WebAsset>& web_assets();

}  // namespace habanero::app
