// rasterize: the visibility op of the differentiable renderer (nvdiffrast-style). Per pixel it
// finds the front triangle of a clip-space mesh and its perspective-correct barycentrics and depth;
// the backward pass maps gradients of barycentrics and depth to clip-space vertex positions.
// Coverage is watertight: vertices are snapped to a fixed-point grid (8 sub-pixel bits) and pixels
// on shared edges go to exactly one triangle (a top-left style tie rule).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"
#include "gg/render/gradient_scatter.h"

namespace gg {

using MatX4d = Eigen::Matrix<double, Eigen::Dynamic, 4>;

// Per-pixel output, row-major, row 0 at the top (see camera.h for the pixel convention).
struct RasterOutput {
  int width = 0;
  int height = 0;
  std::vector<int> tri;       // front triangle per pixel, -1 where no triangle covers the centre
  std::vector<double> bary;   // 2 per pixel: perspective-correct barycentrics (u, v) of the
                              // triangle's vertices 0 and 1; vertex 2 has weight 1 - u - v
  std::vector<double> depth;  // NDC depth z/w in [-1, 1]; +infinity for background
  int num_pixels() const { return width * height; }
};

// Owns the buffers of the op so that repeated calls (one per optimiser iteration) allocate
// nothing once warmed up. One instance per concurrent view.
//
// Triangles are rasterised from both sides (no culling). A triangle with a vertex behind the near
// plane (w <= 0 or z < -w) is dropped rather than clipped: supervision cameras keep the mesh in
// front of them. Work is binned into square tiles that are processed in parallel; results do not
// depend on the thread count.
class Rasterizer {
 public:
  explicit Rasterizer(int tile_size = 32) : tile_size_(tile_size) {}

  // clip: #V by 4 clip-space positions; F: #F by 3 indices into clip (the position index buffer,
  // never one split at UV seams). barycentrics = false leaves out->bary empty (for callers that
  // need only the triangle ids and depths, such as flat shading; rasterize_backward needs them).
  void rasterize(const Eigen::Ref<const MatX4d>& clip, const Eigen::Ref<const MatX3i>& F,
                 int width, int height, RasterOutput* out, bool barycentrics = true);

  // Backward of rasterize. d_bary: 2 per pixel (dL/du, dL/dv); d_depth: 1 per pixel or empty.
  // Adds dL/dclip to *d_clip (#V by 4, must be sized by the caller).
  void rasterize_backward(const Eigen::Ref<const MatX4d>& clip, const Eigen::Ref<const MatX3i>& F,
                          const RasterOutput& rast, const std::vector<double>& d_bary,
                          const std::vector<double>& d_depth, MatX4d* d_clip);

 private:
  struct TriSetup {
    bool valid = false;
    std::int64_t A[3], B[3], C[3];  // edge functions E_k(P) = A P.x + B P.y + C (fixed point)
    std::int64_t bias[3];           // 1 for edges that own their boundary pixels, else 0
    int x0 = 0, x1 = -1, y0 = 0, y1 = -1;  // inclusive pixel bounding box
    double za = 0, zb = 0, zc = 0;          // depth plane in continuous pixel coordinates
  };
  struct VertexSetup {
    bool ok = false;                // in front of the camera and inside the fixed-point range
    double sx = 0, sy = 0, sz = 0;  // continuous pixel coordinates and NDC depth
    std::int64_t X = 0, Y = 0;      // snapped (fixed point)
  };
  int tile_size_;
  std::vector<VertexSetup> verts_;
  std::vector<TriSetup> setup_;
  std::vector<std::vector<int>> bins_;
  render_detail::GradientScatter<4> scatter_;
};

}  // namespace gg
