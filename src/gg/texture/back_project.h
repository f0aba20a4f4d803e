// Back-projection of view images into an atlas: per covered texel, project its surface point into
// the view, keep it when the view's z-buffer shows it (small depth tolerance) and the surface is
// not seen at a grazing angle, sample the image bilinearly and blend by the cosine. A per-texel
// best cosine lets later (generated) views overwrite only where they see the surface better.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/render/camera.h"
#include "gg/texture/texel_geometry.h"

namespace gg {

// The covered texels a camera sees, with their cosines and pixel positions.
struct ViewVisibility {
  std::vector<int> texel;   // indices into TexelGeometry::texels (rows of point/normal)
  std::vector<float> cosine;  // |n . v| in (grazing_cos, 1]
  std::vector<float> px, py;  // continuous pixel coordinates
};

struct VisibilityOptions {
  double grazing_cos = 0.15;      // |n . v| below this: not seen
  double depth_tolerance = 0.0;   // world units; <= 0: 0.2% of the mesh's bounding-box diagonal
};

// Rasterises the mesh in `camera` for its z-buffer and tests every covered texel. `mask` (CV_8U
// of the camera's size, may be empty) further restricts the texels to pixels where it is nonzero.
ViewVisibility visible_texels(const TriMesh& mesh, const TexelGeometry& geometry,
                              const Camera& camera, const cv::Mat& mask = {},
                              const VisibilityOptions& options = {});

// Colour accumulation over the covered texels (rows of TexelGeometry).
struct TexelColors {
  std::vector<cv::Vec3d> sum;  // cosine-weighted colour sums (BGR, 0..255)
  std::vector<double> weight;  // sum of cosines; 0 = unpainted
  std::vector<float> best;     // best cosine seen so far
  explicit TexelColors(std::size_t n = 0) : sum(n, cv::Vec3d(0, 0, 0)), weight(n, 0.0), best(n, 0.f) {}
  bool painted(std::size_t k) const { return weight[k] > 0.0; }
  cv::Vec3d color(std::size_t k) const { return weight[k] > 0 ? sum[k] / weight[k] : cv::Vec3d(0, 0, 0); }
};

// Adds the view image (CV_8UC3, the camera's size) to the texels in `vis`. only_better: a texel
// takes the sample only where this view's cosine beats its best so far (generated views); else
// every visible texel blends it in (the input photographs) with weight cosine^cosine_power.
// Returns the number of texels that were unpainted before and are painted now.
int back_project(const ViewVisibility& vis, const cv::Mat& image, bool only_better,
                 TexelColors* colors, double cosine_power = 1.0);

}  // namespace gg
