// MeshRenderer: the differentiable supervision render of one mesh (fixed topology, moving
// vertices): clip transform -> rasterize -> flat gray shading -> antialias, producing a gray shade
// and an alpha (coverage) channel, with the matching backward pass to vertex positions. It owns
// the edge topology and all buffers, so repeated renders allocate nothing once warmed up.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"
#include "gg/render/antialias.h"
#include "gg/render/camera.h"
#include "gg/render/rasterize.h"
#include "gg/render/shading.h"

namespace gg {

// A row-major image with interleaved channels, row 0 at the top, values in [0, 1].
struct RenderImage {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<double> data;
  double at(int x, int y, int c = 0) const {
    return data[(std::size_t(y) * width + x) * channels + c];
  }
};

struct RenderOptions {
  ShadingOptions shading;
  double background = 0.0;  // gray level of background pixels in the shaded image
  bool antialias = true;    // off: hard silhouettes and no silhouette gradients
  // Only the alpha channel is wanted: no shading (the shade channel holds `background`
  // everywhere and carries no gradient), and antialiasing examines only pixel pairs next to the
  // background. Alpha and its gradient are the same as in a full render.
  bool alpha_only = false;
};

// A supervision image of a mesh from one camera: RGB shade (3 channels, all equal: the shading is
// gray) and alpha (1 channel, antialiased coverage).
struct TargetView {
  Camera camera;
  RenderImage rgb;
  RenderImage alpha;
};

class MeshRenderer {
 public:
  // F: #F by 3 position index buffer of the mesh that will be rendered.
  explicit MeshRenderer(const Eigen::Ref<const MatX3i>& F);

  // Renders V (#V by 3) and returns the 2-channel image (shade, alpha) per pixel, row-major. The
  // state needed by backward() is kept until the next call.
  const std::vector<double>& forward(const Eigen::Ref<const MatX3d>& V, const Camera& camera,
                                     const RenderOptions& options = {});
  // Backward of the last forward(): d_image holds dL/d(shade, alpha) per pixel; adds dL/dV to
  // *d_V (#V by 3, sized by the caller). Differentiated paths: the face normals and light
  // directions of the shading, and the silhouette edges through antialias. (Flat shading is
  // constant over a triangle, so the barycentric path of rasterize carries no gradient here.)
  void backward(const Eigen::Ref<const MatX3d>& V, const std::vector<double>& d_image,
                MatX3d* d_V);

  // Convenience: a TargetView (RGB + alpha) of V.
  TargetView render(const Eigen::Ref<const MatX3d>& V, const Camera& camera,
                    const RenderOptions& options = {});

  // The last forward's triangle ids and depths (flat shading needs no barycentrics: bary is empty).
  const RasterOutput& raster() const { return rast_; }
  const MatX4d& clip() const { return clip_; }
  const MatX3i& faces() const { return F_; }

 private:
  MatX3i F_;
  std::shared_ptr<const Connectivity> topology_;
  Rasterizer rasterizer_;
  Antialiaser antialiaser_;
  RasterOutput rast_;
  Camera camera_;
  RenderOptions options_;
  MatX4d clip_;
  Eigen::VectorXd shade_;
  std::vector<char> visible_;      // per face: covers a pixel of the last forward
  std::vector<int> visible_faces_;
  std::vector<double> color_, image_, d_color_;
  MatX4d d_clip_;
};

// Renders a target view of any mesh (e.g. the guide, with its own F) from a camera.
TargetView render_target_view(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                              const Camera& camera, const RenderOptions& options = {});

}  // namespace gg
