// Silhouette inflation: the built-in guide mesh. A garment mask becomes a coarse, watertight,
// manifold, outward-oriented mesh whose front shell bulges toward the viewer like a balloon and
// whose back shell mirrors it, the two sharing the rim on the mask's outline.
#pragma once

#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/render/image_camera.h"

namespace gg {

struct InflateOptions {
  double depth_to_width = 0.35;  // guide depth (z extent) / width (x extent); callers pass the template's ratio
  int grid_side = 160;           // longest side of the mask bounding box in grid cells used for meshing
  int rim_smoothing = 10;        // passes of 2D smoothing of the rim (removes the pixel staircase)
};

struct InflateResult {
  TriMesh mesh;               // watertight, manifold, consistently oriented (outward normals); x right, y up, z toward the viewer
  PixelFromXy pixel_from_xy;  // (px, py) = A (x, y, 1) in the ORIGINAL mask's pixels (origin top-left, y down); A = make_pixel_from_xy(S, cx, cy) with S = half the longest side of the mask's bounding box in pixels and (cx, cy) its centre, so the mesh's longest side is about 2
};

// Inflates the largest 8-connected component of `mask` (CV_8UC1, > 127 inside).
//
// Meshing: the component's bounding box is covered by a grid whose longest side has
// `grid_side` cells; a cell is inside when more than half of its area is (exact area coverage
// from an integral image). Vertices sit at cell corners, each cell gives two triangles.
// Topology rules, applied on the grid:
//  - cells touching only diagonally (a 2×2 block with two opposite cells inside) are joined by
//    filling one of the two other cells (the one with more mask coverage), so diagonal
//    connections of the mask survive as a thin bridge and no vertex is pinched;
//  - thin parts down to one cell wide are kept: an interior edge whose two ends are both on the
//    rim is split at its midpoint, so every triangle and every interior edge has a vertex off the
//    rim and front and back shells never share more than the rim edges;
//  - holes of at least kMinHoleCells grid cells are kept and become tunnels (genus = number of
//    kept holes, Euler characteristic 2 - 2·holes); smaller holes are filled.
// The rim is then smoothed along its loops (rim_smoothing passes, each vertex staying within
// 0.7 cell of its grid position) and interior vertices are relaxed with the same number of
// passes. Height: the Poisson problem ∇²h = −1 with h = 0 on the rim is solved with linear finite
// elements on the front triangulation (sparse Cholesky), z = ±c·sqrt(h), c chosen so that
// (z extent)/(x extent) = depth_to_width exactly.
//
// Throws InvalidInputError when the mask is empty, is not 8-bit single-channel, its largest
// component has fewer than 20 pixels or fewer than 20 grid cells, or the options are out of
// range (depth_to_width <= 0, grid_side < 8, rim_smoothing < 0).
InflateResult inflate_mask(const cv::Mat& mask, const InflateOptions& options = {});

// Holes of the (grid) mask smaller than this many cells are filled instead of becoming tunnels.
inline constexpr int kMinHoleCells = 9;

}  // namespace gg
