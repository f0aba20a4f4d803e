#include "gg/deform/losses/conformal_loss.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg {

namespace {
constexpr double kMinDet = 1e-14;
}

Eigen::MatrixXd face_tangent_bases(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F) {
  Eigen::MatrixXd B(3 * F.rows(), 2);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(),
                          c = V.row(F(f, 2)).transpose();
    Eigen::Vector3d e1 = b - a;
    Eigen::Vector3d n = e1.cross(c - a);
    if (e1.norm() == 0.0 || n.norm() == 0.0) {
      // A degenerate template face: any orthonormal pair (the term is then not meaningful there,
      // but stays finite).
      B.block<3, 2>(3 * f, 0) << 1, 0, 0, 1, 0, 0;
      continue;
    }
    e1.normalize();
    const Eigen::Vector3d e2 = n.normalized().cross(e1);
    B.block<3, 1>(3 * f, 0) = e1;
    B.block<3, 1>(3 * f, 1) = e2;
  }
  return B;
}

double conformal_loss(const Eigen::Ref<const Eigen::MatrixXd>& J, const Eigen::Ref<const Eigen::MatrixXd>& bases,
                      const Eigen::Ref<const Eigen::VectorXd>& face_areas, Eigen::MatrixXd* grad) {
  const Eigen::Index nf = face_areas.size();
  if (J.rows() != 3 * nf || J.cols() != 3 || bases.rows() != 3 * nf || bases.cols() != 2) {
    throw InvalidInputError(fmt::format(
        "conformal_loss: J is {} by {} and the bases {} by {}, expected {} by 3 and {} by 2", J.rows(),
        J.cols(), bases.rows(), bases.cols(), 3 * nf, 3 * nf));
  }
  const double total = face_areas.sum();
  if (!(total > 0.0) || !std::isfinite(total) || (face_areas.array() < 0.0).any()) {
    throw InvalidInputError("conformal_loss: face areas must be non-negative with a positive finite sum");
  }
  if (grad) grad->resize(J.rows(), 3);
  double e = 0.0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Matrix<double, 3, 2> B = bases.block<3, 2>(3 * f, 0);
    const Eigen::Matrix<double, 3, 2> M = J.block<3, 3>(3 * f, 0).transpose() * B;
    const Eigen::Matrix2d C = M.transpose() * M;
    const double a = C.trace();
    const double d_raw = C.determinant();
    const bool collapsed = d_raw <= kMinDet;
    const double d = collapsed ? kMinDet : d_raw;
    const double sd = std::sqrt(d);
    e += face_areas(f) * (a / sd - 2.0);
    if (!grad) continue;
    Eigen::Matrix<double, 3, 2> dM = 2.0 * M / sd;
    if (!collapsed) {
      Eigen::Matrix2d adj;
      adj << C(1, 1), -C(0, 1), -C(1, 0), C(0, 0);
      dM -= (a / (d * sd)) * (M * adj);
    }
    grad->block<3, 3>(3 * f, 0) = (face_areas(f) / total) * (B * dM.transpose());
  }
  return e / total;
}

Eigen::MatrixXd rest_bases(const Eigen::Ref<const Eigen::MatrixXd>& J,
                           const Eigen::Ref<const Eigen::MatrixXd>& bases) {
  if (J.rows() != bases.rows() || J.cols() != 3 || bases.cols() != 2 || J.rows() % 3 != 0) {
    throw InvalidInputError(fmt::format("rest_bases: J is {} by {} and the bases {} by {}", J.rows(),
                                        J.cols(), bases.rows(), bases.cols()));
  }
  Eigen::MatrixXd out = bases;
  for (Eigen::Index f = 0; f < J.rows() / 3; ++f) {
    const Eigen::Matrix<double, 3, 2> B = bases.block<3, 2>(3 * f, 0);
    const Eigen::Matrix<double, 3, 2> M = J.block<3, 3>(3 * f, 0).transpose() * B;
    const Eigen::Matrix2d C = M.transpose() * M;
    if (!(C.determinant() > kMinDet)) continue;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    const Eigen::Matrix2d inv_sqrt =
        es.eigenvectors() * es.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    out.block<3, 2>(3 * f, 0) = B * inv_sqrt;
  }
  return out;
}

ConformalLoss::ConformalLoss(const Eigen::Ref<const MatX3d>& V0, const Eigen::Ref<const MatX3i>& F,
                             Eigen::VectorXd face_areas, int rest_every)
    : WeightedLossTerm("conf", LossDomain::kJacobians),
      bases_(face_tangent_bases(V0, F)),
      areas_(std::move(face_areas)),
      rest_every_(rest_every) {
  if (rest_every < 0) throw InvalidInputError("conf: the rest-shape interval must be >= 0");
}

double ConformalLoss::unweighted(const LossState& state, MatX3d* grad, LossLog&) {
  if (rest_every_ > 0 && state.iteration > 0 && state.iteration % rest_every_ == 0 &&
      state.iteration > rest_iteration_ && state.J.size() > 0) {
    bases_ = rest_bases(state.J, bases_);
    rest_iteration_ = state.iteration;
  }
  const double e = conformal_loss(state.J, bases_, areas_, grad ? &g_ : nullptr);
  if (grad) *grad = g_;
  return e;
}

}  // namespace gg
