// The input image's own camera. A result that lies "in the image's frame" maps to the image by a
// 2×3 matrix pixel_from_xy: (px, py) = A · (x, y, 1), pixels with the origin at the top-left corner
// and y down. For a similarity (A = [[s, 0, cx], [0, -s, cy]]) this is an orthographic camera
// looking down -Z, which renders a mesh exactly where the garment is in the image.
#pragma once

#include <Eigen/Core>

#include "gg/render/camera.h"

namespace gg {

using PixelFromXy = Eigen::Matrix<double, 2, 3>;

// A = [[s, 0, cx], [0, -s, cy]]: x = (px - cx) / s, y = (cy - py) / s.
PixelFromXy make_pixel_from_xy(double s, double cx, double cy);

// The orthographic camera (eye on +Z, looking down -Z, Y up) of a width×height image whose pixels
// are A · (x, y, 1). Throws InvalidInputError unless A is a similarity with A(0,0) = -A(1,1) > 0
// and no shear. `depth_range` must cover the mesh's z extent (near/far planes at ±depth_range).
Camera image_camera(const PixelFromXy& A, int width, int height, double depth_range = 10.0);

// The same camera for the image downscaled by `factor` (< 1 shrinks): pixel_from_xy scaled.
PixelFromXy scale_pixel_from_xy(const PixelFromXy& A, double factor);

}  // namespace gg
