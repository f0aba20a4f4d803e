#include <gtest/gtest.h>

#include "deform/test_loss_common.h"
#include "gg/core/errors.h"
#include "gg/deform/losses/jacobian_identity_loss.h"

TEST(JacobianIdentityLoss, ZeroAtIdentityAndAreaWeighted) {
  const int nf = 3;
  Eigen::MatrixXd J(3 * nf, 3);
  for (int f = 0; f < nf; ++f) J.block<3, 3>(3 * f, 0).setIdentity();
  const Eigen::Vector3d A(1.0, 2.0, 5.0);
  Eigen::MatrixXd G;
  EXPECT_EQ(gg::jacobian_identity_loss(J, A, &G), 0.0);
  EXPECT_EQ(G.norm(), 0.0);
  // Face 2 off by 2 in one entry: E = 5 * 4 / 8.
  J(3 * 2 + 1, 0) = 2.0;
  EXPECT_DOUBLE_EQ(gg::jacobian_identity_loss(J, A, nullptr), 2.5);
}

TEST(JacobianIdentityLoss, GradientMatchesFiniteDifferences) {
  const int nf = 20;
  gg::Rng rng(3);
  gg::MatX3d J = gg::test::jitter(gg::MatX3d::Zero(3 * nf, 3), 0.5, 1);
  for (int f = 0; f < nf; ++f) J.block<3, 3>(3 * f, 0) += Eigen::Matrix3d::Identity();
  Eigen::VectorXd A(nf);
  for (int f = 0; f < nf; ++f) A(f) = rng.uniform(0.1, 2.0);
  Eigen::MatrixXd G;
  gg::jacobian_identity_loss(J, A, &G);
  auto E = [&](const gg::MatX3d& X) { return gg::jacobian_identity_loss(X, A, nullptr); };
  EXPECT_LT(gg::test::fd_max_rel_error(E, J, G, 8, 1e-5, 4), 1e-8);
}

TEST(JacobianIdentityLoss, RejectsBadInput) {
  const Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, 3);
  EXPECT_THROW(gg::jacobian_identity_loss(J, Eigen::Vector3d(1, 1, 1), nullptr),
               gg::InvalidInputError);
  EXPECT_THROW(gg::jacobian_identity_loss(J, Eigen::Vector2d(0, 0), nullptr),
               gg::InvalidInputError);
  EXPECT_THROW(gg::jacobian_identity_loss(J, Eigen::Vector2d(-1, 2), nullptr),
               gg::InvalidInputError);
  EXPECT_THROW(
      gg::jacobian_identity_loss(Eigen::MatrixXd::Zero(6, 2), Eigen::Vector2d(1, 1), nullptr),
      gg::InvalidInputError);
}
