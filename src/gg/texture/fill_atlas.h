// Filling what no view reaches: a harmonic fill on the mesh surface (per-vertex colours from a
// Laplacian with the painted vertices fixed, so charts on both sides of a UV seam agree), and gutter
// padding by iterative dilation so that bilinear lookups and mip-maps never reach the gutter.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/texture/back_project.h"
#include "gg/texture/texel_geometry.h"

namespace gg {

// Vertex colours (#V, BGR 0..255) from the painted texels. A vertex whose surrounding texels
// (splatted by barycentric weight) are at least half painted is fixed to their mean colour; the
// other vertices solve the uniform graph Laplacian (L x = 0) with the fixed ones as boundary
// conditions. Components with no fixed vertex take the mean painted colour (gray if none).
// Returns the fraction of vertices that were fixed through *fixed_fraction when not null.
std::vector<cv::Vec3d> harmonic_vertex_colors(const TriMesh& mesh, const TexelGeometry& geometry,
                                              const TexelColors& colors,
                                              double* fixed_fraction = nullptr);

// Pads an atlas in place: `filled` (CV_8U, nonzero = has a colour) grows `iterations` texels
// into the gutter; each new texel is the mean of its filled 8-neighbours. Updates `filled`.
void pad_atlas(cv::Mat* atlas, cv::Mat* filled, int iterations);

}  // namespace gg
