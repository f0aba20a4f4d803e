#include "gg/deform/losses/jacobian_identity_loss.h"

#include <cmath>

#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg {

double jacobian_identity_loss(const Eigen::Ref<const Eigen::MatrixXd>& J,
                              const Eigen::Ref<const Eigen::VectorXd>& face_areas,
                              Eigen::MatrixXd* grad) {
  const Eigen::Index nf = face_areas.size();
  if (J.rows() != 3 * nf || J.cols() != 3) {
    throw InvalidInputError(
        fmt::format("jacobian_identity_loss: J is {} by {}, expected {} by 3 "
                    "for {} faces",
                    J.rows(), J.cols(), 3 * nf, nf));
  }
  const double total = face_areas.sum();
  if (!(total > 0.0) || !std::isfinite(total) || (face_areas.array() < 0.0).any()) {
    throw InvalidInputError(
        "jacobian_identity_loss: face areas must be non-negative with a positive finite sum");
  }
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  double e = 0.0;
  if (grad) grad->resize(J.rows(), 3);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Matrix3d D = J.block<3, 3>(3 * f, 0) - I;
    e += face_areas(f) * D.squaredNorm();
    if (grad) grad->block<3, 3>(3 * f, 0) = (2.0 * face_areas(f) / total) * D;
  }
  return e / total;
}

double JacobianIdentityLoss::unweighted(const LossState& state, MatX3d* grad, LossLog&) {
  const double e = jacobian_identity_loss(state.J, areas_, grad ? &g_ : nullptr);
  if (grad) *grad = g_;
  return e;
}

}  // namespace gg
