#include "gg/eval/silhouette.h"

#include <algorithm>
#include <cmath>

#include "gg/render/camera.h"
#include "gg/render/image_camera.h"
#include "gg/render/rasterize.h"

namespace gg {

SilhouetteWindow window_around(const MatX3d& A, const MatX3d& B, int size) {
  Eigen::RowVector2d lo = A.leftCols<2>().colwise().minCoeff().cwiseMin(B.leftCols<2>().colwise().minCoeff());
  Eigen::RowVector2d hi = A.leftCols<2>().colwise().maxCoeff().cwiseMax(B.leftCols<2>().colwise().maxCoeff());
  const double side = 1.05 * std::max((hi - lo).maxCoeff(), 1e-12);
  const Eigen::RowVector2d c = 0.5 * (lo + hi);
  return {c.x() - 0.5 * side, c.y() - 0.5 * side, side, size};
}

cv::Mat coverage_mask(const MatX3d& V, const MatX3i& F, const Camera& camera) {
  Rasterizer rasterizer;
  RasterOutput out;
  rasterizer.rasterize(clip_positions(V, camera), F, camera.width, camera.height, &out);
  cv::Mat mask(camera.height, camera.width, CV_8U);
  for (int y = 0; y < camera.height; ++y) {
    unsigned char* row = mask.ptr<unsigned char>(y);
    for (int x = 0; x < camera.width; ++x) row[x] = out.tri[std::size_t(y) * camera.width + x] >= 0 ? 255 : 0;
  }
  return mask;
}

cv::Mat silhouette_in_image(const MatX3d& V, const MatX3i& F, const Eigen::Matrix<double, 2, 3>& A,
                            int width, int height) {
  // The orthographic camera's depth range must hold the whole mesh (near/far at +-range).
  const double range = V.rows() == 0 ? 1.0 : 2.0 * V.col(2).cwiseAbs().maxCoeff() + 1.0;
  return coverage_mask(V, F, image_camera(A, width, height, range));
}

cv::Mat front_silhouette(const MatX3d& V, const MatX3i& F, const SilhouetteWindow& w) {
  // The window as an image: pixel = s (x - x0, y0 + side - y), rows growing downward.
  const double s = w.size / w.side;
  return silhouette_in_image(V, F, make_pixel_from_xy(s, -w.x0 * s, (w.y0 + w.side) * s), w.size,
                             w.size);
}

double mask_iou(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size());
  const int inter = cv::countNonZero(a & b);
  const int uni = cv::countNonZero(a | b);
  return uni == 0 ? 1.0 : double(inter) / uni;
}

}  // namespace gg
