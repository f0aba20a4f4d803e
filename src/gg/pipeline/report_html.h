// The HTML report of `generate`: the result drawn over the input image (outline and textured
// overlay), an interactive 3D view of the GLB (the three.js viewer and the GLB inlined, so the page
// works from file:// with no network), renders, loss curves, loss terms and mesh quality.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace gg {

struct ReportAssets {
  std::string glb;             // the GLB's bytes, inlined (base64) for the 3D view; empty = none
  int input_width = 0;         // input.png as written (pixels)
  int input_height = 0;
  double input_scale = 1.0;    // input.png pixels per original image pixel (1 = original resolution)
  std::vector<std::string> outlines;  // the placed result's outline polygons in input.png pixels, "x,y x,y ..."
  bool overlay = false;        // renders/overlay.png (the textured result in the image camera) exists
};

// The page for a report.json object (as written by generate) and the files beside it.
std::string report_html(const nlohmann::json& report, const ReportAssets& assets = {});

// Standard base64 (RFC 4648, with padding).
std::string base64_encode(std::string_view bytes);

}  // namespace gg
