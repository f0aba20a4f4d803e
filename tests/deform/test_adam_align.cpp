#include <gtest/gtest.h>

#include "gg/core/errors.h"
#include "gg/deform/adam.h"
#include "gg/geometry/align.h"
#include "gg/mesh/primitives.h"

TEST(Adam, MinimisesQuadratic) {
  Eigen::MatrixXd x(2, 2);
  x << 3, -2, 1, 5;
  Eigen::MatrixXd target(2, 2);
  target << 1, 1, -1, 0.5;
  gg::Adam adam(2, 2, {.lr = 0.05});
  for (int i = 0; i < 2000; ++i) adam.step(x, 2.0 * (x - target));
  EXPECT_LT((x - target).norm(), 1e-3);
}

TEST(Adam, FirstStepHasLearningRateSize) {
  // Bias correction makes the first step exactly lr in every coordinate with a non-zero gradient.
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(1, 3);
  Eigen::MatrixXd g(1, 3);
  g << 10, -0.001, 3;
  gg::Adam adam(1, 3, {.lr = 0.1});
  adam.step(x, g);
  EXPECT_NEAR(x(0, 0), -0.1, 1e-6);
  EXPECT_NEAR(x(0, 1), 0.1, 1e-3);
  EXPECT_NEAR(x(0, 2), -0.1, 1e-6);
}

TEST(Align, UnitBoxFrameRoundTrip) {
  gg::TriMesh m = gg::make_tube(0.3, 1.5, 12, 4);
  m.V.col(0).array() += 7.0;
  const gg::Similarity s = gg::unit_box_frame(m.V);
  const gg::MatX3d W = s.to_frame(m.V);
  const Eigen::RowVector3d lo = W.colwise().minCoeff(), hi = W.colwise().maxCoeff();
  EXPECT_NEAR((hi - lo).maxCoeff(), 2.0, 1e-12);
  EXPECT_LT((0.5 * (lo + hi)).norm(), 1e-12);
  EXPECT_LT((s.from_frame(W) - m.V).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Align, DegenerateBoxThrows) {
  gg::MatX3d V = gg::MatX3d::Ones(4, 3);
  EXPECT_THROW(gg::unit_box_frame(V), gg::InvalidInputError);
}
