// generate --body: after texturing, fit a body to the generated garment and drape the garment on
// it with the cloth simulator; the draped garment, the body and a picture go into the outputs.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct DrapeOptions {
  std::string body;          // "default", FILE.npz or a body mesh
  int frames = 120;          // frames simulated at `fps`
  double fps = 24.0;
  // Solver substeps per frame. Twice the simulator's default: generated strap dresses ended at
  // 22-31% max edge strain with 20 and at 10% with 40 (docs/SIMULATE.md), for about 1.6x the time.
  int substeps = 40;
  // Metres front to back a garment needs to be worn. A shallower one (the procedural templates
  // lie flat, 0.14 m deep, against a body's 0.22-0.25 m) is given this depth first, Z scaled about
  // its centre, and then fitted and draped: fitted flat, the body is left inside it or shrunk off
  // it, and the drape falls through. 0: keep the garment's depth.
  double wearable_depth_m = 0.24;
};

// Writes dir/body.obj, dir/draped.obj (the garment's vertices, UVs and faces in its order, draped
// positions, its frame and units) and dir/renders/draped.png; returns the report section
// {"fit": ..., "drape": {frames, final stats}, "depth": {"garment_m", "worn_m"}}.
nlohmann::json fit_and_drape(const TriMesh& garment, const std::filesystem::path& dir,
                             const DrapeOptions& options);

}  // namespace gg
