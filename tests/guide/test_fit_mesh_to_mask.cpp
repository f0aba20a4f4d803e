// The one mesh-to-mask placement: the mesh's XY box inside the mask's box, uniform scale.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/guide/fit_mesh_to_mask.h"

namespace gg {
namespace {

Eigen::MatrixX3d box_corners(double x0, double y0, double x1, double y1) {
  Eigen::MatrixX3d V(4, 3);
  V << x0, y0, 0, x1, y0, 0.3, x1, y1, -0.2, x0, y1, 0;
  return V;
}

Eigen::Vector2d apply(const PixelFromXy& A, double x, double y) { return A * Eigen::Vector3d(x, y, 1.0); }

TEST(FitMeshToMask, SameProportionsFillTheBoxExactly) {
  cv::Mat mask(200, 300, CV_8U, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(50, 40, 100, 150), cv::Scalar(255), cv::FILLED);  // x 50..149, y 40..189
  const PixelFromXy A = fit_mesh_to_mask(box_corners(-1, -3, 1, 0), mask);       // 2 x 3, like 100 x 150
  // Top-left of the mesh (x min, y max) lands on the box's top-left pixel corner, bottom-right on
  // its bottom-right: pixel boxes span [x, x + width).
  EXPECT_NEAR(apply(A, -1, 0).x(), 50.0, 1e-9);
  EXPECT_NEAR(apply(A, -1, 0).y(), 40.0, 1e-9);
  EXPECT_NEAR(apply(A, 1, -3).x(), 150.0, 1e-9);
  EXPECT_NEAR(apply(A, 1, -3).y(), 190.0, 1e-9);
  EXPECT_NEAR(A(0, 0), -A(1, 1), 1e-12);  // a similarity, y flipped
  EXPECT_EQ(A(0, 1), 0.0);
}

TEST(FitMeshToMask, OtherProportionsStayInsideTheBoxCentred) {
  cv::Mat mask(200, 300, CV_8U, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(50, 40, 100, 150), cv::Scalar(255), cv::FILLED);
  // A square mesh in a 100 x 150 box: the width decides (the smaller ratio), centred vertically.
  const PixelFromXy A = fit_mesh_to_mask(box_corners(0, 0, 4, 4), mask);
  EXPECT_NEAR(A(0, 0), 25.0, 1e-9);
  EXPECT_NEAR(apply(A, 0, 4).x(), 50.0, 1e-9);
  EXPECT_NEAR(apply(A, 4, 0).x(), 150.0, 1e-9);
  EXPECT_NEAR(apply(A, 2, 2).y(), 115.0, 1e-9);
  EXPECT_NEAR(apply(A, 0, 4).y(), 65.0, 1e-9);  // inside the box, not overflowing it
  // A tall mesh: the height decides.
  const PixelFromXy B = fit_mesh_to_mask(box_corners(0, 0, 1, 6), mask);
  EXPECT_NEAR(B(0, 0), 25.0, 1e-9);
  EXPECT_NEAR(apply(B, 0.5, 3).x(), 100.0, 1e-9);
}

TEST(FitMeshToMask, EmptyMaskOrFlatMeshIsRefused) {
  const cv::Mat empty(50, 50, CV_8U, cv::Scalar(0));
  EXPECT_THROW(fit_mesh_to_mask(box_corners(0, 0, 1, 1), empty), InvalidInputError);
  cv::Mat mask(50, 50, CV_8U, cv::Scalar(255));
  EXPECT_THROW(fit_mesh_to_mask(box_corners(0, 0, 0, 1), mask), InvalidInputError);
}

}  // namespace
}  // namespace gg
