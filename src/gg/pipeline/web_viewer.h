// The three.js garment viewer (web/viewer/, bundled by esbuild at build time) compiled into the
// library, so pages the program writes (report.html) carry it inline and work from file://.
#pragma once

#include <string_view>

namespace gg {

// The bundle's JavaScript (an IIFE that sets window.GarmentViewer, see web/viewer/viewer.js); empty
// when the build had no node_modules (configure warns; make deps installs it).
std::string_view web_viewer_bundle();

}  // namespace gg
