// Texture enhancement (the SDEdit step of the method): the finished atlas is rendered from a few
// orbit views, each view is handed to an enhancer (a Painter, e.g. a CommandPainter running the
// user's image-to-image model) and the enhanced views are back-projected into the atlas.
#pragma once

#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/texture/painter.h"

namespace gg {

struct EnhanceOptions {
  int views = 4;             // orbit views every 360/views degrees of azimuth, from the front
  double elevation_deg = 10.0;
  int view_size = 512;       // each view is view_size x view_size pixels
  double grazing_cos = 0.3;  // |n . v| below this: a view does not change the texel
  double cosine_power = 2.0;  // views blend with weight cosine^cosine_power
  int padding = 16;          // gutter texels padded again after the update
};

// mesh: the garment with UVs; texture: its CV_8UC3 atlas (OBJ convention), updated in place.
// Every covered texel seen by at least one view takes the cosine-weighted mean of the enhanced
// views' colours; unseen texels keep theirs. The enhancer receives in ViewRequest: render = the
// textured view, mask and unpainted = the mesh pixels, depth, camera, index, and the prompt with
// the view's azimuth appended. Returns a report {views, enhanced_fraction, enhancer}. Throws
// InvalidInputError for a mesh without UVs or an atlas that is not 8-bit BGR square; whatever the
// enhancer throws passes through (the atlas is then unchanged).
nlohmann::json enhance_texture(const TriMesh& mesh, cv::Mat* texture, Painter& enhancer,
                               const std::string& prompt, const EnhanceOptions& options = {});

}  // namespace gg
