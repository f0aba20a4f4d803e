#include "gg/guide/fit_mesh_to_mask.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"

namespace gg {

PixelFromXy fit_mesh_to_mask(const Eigen::Ref<const Eigen::MatrixX3d>& V, const cv::Mat& mask) {
  if (mask.empty() || mask.type() != CV_8UC1) throw InvalidInputError("the garment mask is empty or not 8-bit");
  const cv::Rect box = cv::boundingRect(mask > 127);
  if (box.area() == 0) throw InvalidInputError("the garment mask is empty");
  if (V.rows() == 0) throw InvalidInputError("the mesh has no vertices");
  const double x0 = V.col(0).minCoeff(), x1 = V.col(0).maxCoeff();
  const double y0 = V.col(1).minCoeff(), y1 = V.col(1).maxCoeff();
  if (!(x1 - x0 > 0.0) || !(y1 - y0 > 0.0)) {
    throw InvalidInputError("the mesh has no extent in x or y, it cannot be placed on the mask");
  }
  const double s = std::min(box.width / (x1 - x0), box.height / (y1 - y0));
  const double bx = box.x + 0.5 * box.width, by = box.y + 0.5 * box.height;
  const double mx = 0.5 * (x0 + x1), my = 0.5 * (y0 + y1);
  return make_pixel_from_xy(s, bx - s * mx, by + s * my);
}

}  // namespace gg
