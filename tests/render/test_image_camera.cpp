#include <gtest/gtest.h>

#include "gg/core/errors.h"
#include "gg/render/image_camera.h"

TEST(ImageCamera, ProjectsPointsWherePixelFromXyDoes) {
  const gg::PixelFromXy A = gg::make_pixel_from_xy(120.0, 310.0, 205.0);
  const gg::Camera cam = gg::image_camera(A, 640, 480);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.7, -0.4, 0.3),
                                  Eigen::Vector3d(-1.2, 1.1, -0.5)}) {
    const Eigen::Vector2d px = cam.project_to_pixel(p);
    const Eigen::Vector2d expected = A * Eigen::Vector3d(p.x(), p.y(), 1.0);
    EXPECT_NEAR(px.x(), expected.x(), 1e-9);
    EXPECT_NEAR(px.y(), expected.y(), 1e-9);
  }
}

TEST(ImageCamera, RejectsShear) {
  gg::PixelFromXy A = gg::make_pixel_from_xy(1.0, 0.0, 0.0);
  A(0, 1) = 0.1;
  EXPECT_THROW(gg::image_camera(A, 10, 10), gg::InvalidInputError);
}
