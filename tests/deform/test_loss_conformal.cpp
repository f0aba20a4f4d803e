#include <gtest/gtest.h>

#include <cmath>

#include "deform/test_loss_common.h"
#include "gg/core/errors.h"
#include "gg/deform/jacobian_deformer.h"
#include "gg/deform/losses/conformal_loss.h"
#include "gg/geometry/face_areas.h"

namespace {

// Jacobian blocks (transposed deformation Jacobians) of the linear map x -> D x on every face.
Eigen::MatrixXd blocks_of(const Eigen::Matrix3d& D, Eigen::Index nf) {
  Eigen::MatrixXd J(3 * nf, 3);
  for (Eigen::Index f = 0; f < nf; ++f) J.block<3, 3>(3 * f, 0) = D.transpose();
  return J;
}

TEST(ConformalLoss, ZeroForSimilaritiesPositiveForShear) {
  const gg::TriMesh m = gg::test::perturbed_grid(4, 3, 5, 0.0);  // flat, in the XY plane
  const Eigen::MatrixXd B = gg::face_tangent_bases(m.V, m.F);
  const Eigen::VectorXd A = Eigen::VectorXd::Ones(m.F.rows());
  const Eigen::Index nf = m.F.rows();
  Eigen::MatrixXd G;
  EXPECT_NEAR(gg::conformal_loss(blocks_of(Eigen::Matrix3d::Identity(), nf), B, A, &G), 0.0, 1e-12);
  EXPECT_LT(G.norm(), 1e-10);
  // Scale 3 and a rotation about Z: still conformal.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(gg::conformal_loss(blocks_of(3.0 * R, nf), B, A, nullptr), 0.0, 1e-12);
  // Anything along the normal does not count (the map is restricted to the face's plane).
  Eigen::Matrix3d N = Eigen::Matrix3d::Identity();
  N(2, 2) = 7.0;
  EXPECT_NEAR(gg::conformal_loss(blocks_of(N, nf), B, A, nullptr), 0.0, 1e-12);
  // Stretch by 2 along X only: s1/s2 + s2/s1 - 2 = 2 + 0.5 - 2.
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  S(0, 0) = 2.0;
  EXPECT_NEAR(gg::conformal_loss(blocks_of(S, nf), B, A, nullptr), 0.5, 1e-12);
}

TEST(ConformalLoss, GradientMatchesFiniteDifferences) {
  const gg::TriMesh m = gg::test::perturbed_grid(4, 4, 11, 0.05);  // not flat
  const Eigen::Index nf = m.F.rows();
  const Eigen::MatrixXd B = gg::face_tangent_bases(m.V, m.F);
  const Eigen::VectorXd A = gg::face_areas(m.V, m.F);
  for (double amp : {0.05, 0.4}) {
    gg::MatX3d J = gg::test::jitter(gg::MatX3d::Zero(3 * nf, 3), amp, 2);
    for (Eigen::Index f = 0; f < nf; ++f) J.block<3, 3>(3 * f, 0) += Eigen::Matrix3d::Identity();
    Eigen::MatrixXd G;
    gg::conformal_loss(J, B, A, &G);
    auto E = [&](const gg::MatX3d& X) { return gg::conformal_loss(X, B, A, nullptr); };
    EXPECT_LT(gg::test::fd_max_rel_error(E, J, G, 8, 1e-6, 4), 1e-6) << "amp " << amp;
  }
}

TEST(ConformalLoss, TermMatchesTheFunctionAndItsWeight) {
  const gg::TriMesh m = gg::test::perturbed_grid(3, 3, 4, 0.03);
  const Eigen::Index nf = m.F.rows();
  const Eigen::VectorXd A = gg::face_areas(m.V, m.F);
  gg::MatX3d J = gg::test::jitter(gg::MatX3d::Zero(3 * nf, 3), 0.2, 8);
  for (Eigen::Index f = 0; f < nf; ++f) J.block<3, 3>(3 * f, 0) += Eigen::Matrix3d::Identity();
  gg::ConformalLoss term(m.V, m.F, A);
  gg::LossWeights w({{"conf", 3.0}});
  gg::LossState s{m.V, J, 0, nullptr, &w};
  gg::MatX3d G;
  gg::LossLog log;
  const double e = term.value_and_gradient(s, &G, log);
  Eigen::MatrixXd G0;
  const double e0 = gg::conformal_loss(J, gg::face_tangent_bases(m.V, m.F), A, &G0);
  EXPECT_NEAR(e, 3.0 * e0, 1e-12);
  EXPECT_NEAR(log.at("conf"), e0, 1e-12);
  EXPECT_LT((G - 3.0 * G0).norm(), 1e-12);
}

TEST(ConformalLoss, RejectsBadInput) {
  const Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, 3), B = Eigen::MatrixXd::Zero(6, 2);
  EXPECT_THROW(gg::conformal_loss(J, B, Eigen::Vector3d(1, 1, 1), nullptr), gg::InvalidInputError);
  EXPECT_THROW(gg::conformal_loss(J, B, Eigen::Vector2d(-1, 2), nullptr), gg::InvalidInputError);
  EXPECT_THROW(gg::conformal_loss(J, Eigen::MatrixXd::Zero(6, 3), Eigen::Vector2d(1, 1), nullptr),
               gg::InvalidInputError);
}

}  // namespace

// Re-linearised bases measure distortion from the shape they were taken at: zero there, the
// plain energy of the relative map afterwards, and the gradient stays exact (B' is not
// orthonormal, so this also checks that the kernel never assumes it is).
TEST(ConformalLoss, RestBasesMeasureDistortionFromTheUpdatedShape) {
  const gg::TriMesh m = gg::test::perturbed_grid(4, 3, 5, 0.0);  // flat, in the XY plane
  const Eigen::Index nf = m.F.rows();
  const Eigen::MatrixXd B = gg::face_tangent_bases(m.V, m.F);
  const Eigen::VectorXd A = Eigen::VectorXd::Ones(nf);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  S(0, 0) = 2.0;  // the garment stretched 2x along X
  const Eigen::MatrixXd Js = blocks_of(S, nf);
  ASSERT_NEAR(gg::conformal_loss(Js, B, A, nullptr), 0.5, 1e-12);
  const Eigen::MatrixXd R = gg::rest_bases(Js, B);
  Eigen::MatrixXd G;
  EXPECT_NEAR(gg::conformal_loss(Js, R, A, &G), 0.0, 1e-12);
  EXPECT_LT(G.norm(), 1e-10);
  // Stretching 2x again along X from the new rest is the same relative distortion as the first
  // stretch; a 2x stretch along Y undoes the first one (a similarity of the template).
  Eigen::Matrix3d S4 = Eigen::Matrix3d::Identity();
  S4(0, 0) = 4.0;
  EXPECT_NEAR(gg::conformal_loss(blocks_of(S4, nf), R, A, nullptr), 0.5, 1e-12);
  Eigen::Matrix3d S22 = 2.0 * Eigen::Matrix3d::Identity();
  EXPECT_NEAR(gg::conformal_loss(blocks_of(S22, nf), R, A, nullptr), 0.5, 1e-12);

  const gg::TriMesh c = gg::test::perturbed_grid(4, 4, 11, 0.05);
  const Eigen::Index nc = c.F.rows();
  gg::MatX3d J = gg::test::jitter(gg::MatX3d::Zero(3 * nc, 3), 0.3, 2);
  for (Eigen::Index f = 0; f < nc; ++f) J.block<3, 3>(3 * f, 0) += Eigen::Matrix3d::Identity();
  const Eigen::MatrixXd Rc = gg::rest_bases(J, gg::face_tangent_bases(c.V, c.F));
  const gg::MatX3d J2 = gg::test::jitter(J, 0.2, 5);
  const Eigen::VectorXd Ac = gg::face_areas(c.V, c.F);
  gg::conformal_loss(J2, Rc, Ac, &G);
  auto E = [&](const gg::MatX3d& X) { return gg::conformal_loss(X, Rc, Ac, nullptr); };
  EXPECT_LT(gg::test::fd_max_rel_error(E, J2, G, 8, 1e-6, 4), 1e-6);
}

TEST(ConformalLoss, TheTermUpdatesItsRestShapeOnSchedule) {
  const gg::TriMesh m = gg::test::perturbed_grid(3, 3, 4, 0.0);
  const Eigen::Index nf = m.F.rows();
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  S(1, 1) = 3.0;
  const Eigen::MatrixXd J = blocks_of(S, nf);
  const Eigen::VectorXd A = gg::face_areas(m.V, m.F);
  gg::ConformalLoss fixed(m.V, m.F, A), moving(m.V, m.F, A, 10);
  gg::LossLog log;
  for (int it : {0, 5, 9}) {
    gg::LossState s{m.V, J, it, nullptr, nullptr};
    EXPECT_NEAR(moving.value_and_gradient(s, nullptr, log), fixed.value_and_gradient(s, nullptr, log), 1e-12) << it;
  }
  EXPECT_EQ(moving.rest_iteration(), -1);
  gg::LossState s10{m.V, J, 10, nullptr, nullptr};
  EXPECT_GT(fixed.value_and_gradient(s10, nullptr, log), 0.5);
  EXPECT_NEAR(moving.value_and_gradient(s10, nullptr, log), 0.0, 1e-12);
  EXPECT_EQ(moving.rest_iteration(), 10);
  // Evaluations later in the same iteration (line searches, finite differences) do not move it.
  const Eigen::MatrixXd J2 = blocks_of(Eigen::Matrix3d::Identity(), nf);
  gg::LossState s10b{m.V, J2, 10, nullptr, nullptr};
  EXPECT_GT(moving.value_and_gradient(s10b, nullptr, log), 0.5);
  EXPECT_EQ(moving.rest_iteration(), 10);
  EXPECT_THROW(gg::ConformalLoss(m.V, m.F, A, -1), gg::InvalidInputError);
}
