// Front-view silhouettes for evaluation: orthographic projection along -Z (the front faces +Z)
// into a square window of the XY plane or through an image's pixel_from_xy, drawn by the
// differentiable rasterizer under its pixel convention, and the one IoU of two masks.
#pragma once

#include <opencv2/core.hpp>

#include "gg/mesh/tri_mesh.h"
#include "gg/render/camera.h"

namespace gg {

// A square window [x0, x0 + side] × [y0, y0 + side] of the XY plane mapped to size×size pixels.
struct SilhouetteWindow {
  double x0 = -1.1, y0 = -1.1, side = 2.2;
  int size = 512;
};

// A window that contains the XY bounding boxes of both vertex sets with a 5% margin.
SilhouetteWindow window_around(const MatX3d& A, const MatX3d& B, int size);

// 8-bit mask (camera.width x camera.height, 255 inside) of the pixels whose centre the mesh covers
// in `camera`, drawn by the rasterizer the losses use (gg::Rasterizer: pixel centres at +0.5,
// watertight edges). Every evaluation silhouette below is one of these.
cv::Mat coverage_mask(const MatX3d& V, const MatX3i& F, const Camera& camera);

// 8-bit mask (255 inside) of the mesh's front orthographic silhouette.
cv::Mat front_silhouette(const MatX3d& V, const MatX3i& F, const SilhouetteWindow& w);

// 8-bit mask (width × height) of the mesh drawn into an image through pixel_from_xy: vertex
// (x, y, z) lands at pixel A · (x, y, 1) (origin top-left, y down). This is how a generated
// garment is checked against the photo's garment.
cv::Mat silhouette_in_image(const MatX3d& V, const MatX3i& F, const Eigen::Matrix<double, 2, 3>& A,
                            int width, int height);

// Intersection over union of two same-sized masks (non-zero = inside); 1 when both are empty.
double mask_iou(const cv::Mat& a, const cv::Mat& b);

}  // namespace gg
