#include "gg/render/image_camera.h"

#include <cmath>

#include "gg/core/errors.h"

namespace gg {

PixelFromXy make_pixel_from_xy(double s, double cx, double cy) {
  PixelFromXy A;
  A << s, 0.0, cx, 0.0, -s, cy;
  return A;
}

Camera image_camera(const PixelFromXy& A, int width, int height, double depth_range) {
  const double s = A(0, 0);
  if (!(s > 0.0) || std::abs(A(1, 1) + s) > 1e-9 * s || A(0, 1) != 0.0 || A(1, 0) != 0.0 ||
      width < 1 || height < 1) {
    throw InvalidInputError("pixel_from_xy must be [[s, 0, cx], [0, -s, cy]] with s > 0");
  }
  // World point seen at the image centre.
  const double x = (0.5 * width - A(0, 2)) / s;
  const double y = (A(1, 2) - 0.5 * height) / s;
  Camera c = make_orthographic_camera(Eigen::Vector3d(x, y, depth_range), Eigen::Vector3d(x, y, 0.0),
                                      Eigen::Vector3d::UnitY(), 0.5 * height / s, width, height);
  c.near_plane = 0.0;
  c.far_plane = 2.0 * depth_range;
  return c;
}

PixelFromXy scale_pixel_from_xy(const PixelFromXy& A, double factor) { return A * factor; }

}  // namespace gg
