#include "gg/body/lbs.h"

#include <cmath>

#include "gg/core/parallel.h"

namespace gg::body {

Eigen::Matrix3d rodrigues(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  if (theta < 1e-12) {
    // First-order expansion keeps the map smooth through 0 (I + [r]x).
    Eigen::Matrix3d K;
    K << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    return Eigen::Matrix3d::Identity() + K;
  }
  const Eigen::Vector3d k = r / theta;
  Eigen::Matrix3d K;
  K << 0, -k.z(), k.y(), k.z(), 0, -k.x(), -k.y(), k.x(), 0;
  return Eigen::Matrix3d::Identity() + std::sin(theta) * K + (1 - std::cos(theta)) * K * K;
}

std::vector<Affine34> forward_kinematics(const Eigen::Ref<const MatX3d>& J,
                                         const std::vector<int>& parents,
                                         const std::vector<Eigen::Matrix3d>& R) {
  const int n = static_cast<int>(parents.size());
  std::vector<Affine34> G(n);
  for (int j = 0; j < n; ++j) {
    const int p = parents[j];
    if (p < 0) {
      G[j].leftCols<3>() = R[j];
      G[j].col(3) = J.row(j).transpose();
    } else {
      const Eigen::Vector3d t = (J.row(j) - J.row(p)).transpose();
      G[j].leftCols<3>() = G[p].leftCols<3>() * R[j];
      G[j].col(3) = G[p].leftCols<3>() * t + G[p].col(3);
    }
  }
  return G;
}

std::vector<Affine34> skinning_transforms(const Eigen::Ref<const MatX3d>& J,
                                          const std::vector<Affine34>& G) {
  std::vector<Affine34> A(G.size());
  for (size_t j = 0; j < G.size(); ++j) {
    A[j] = G[j];
    A[j].col(3) = G[j].col(3) - G[j].leftCols<3>() * J.row(static_cast<Eigen::Index>(j)).transpose();
  }
  return A;
}

MatX3d linear_blend_skinning(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const Eigen::MatrixXd>& W,
                             const std::vector<Affine34>& A) {
  MatX3d out(V.rows(), 3);
  const int nj = static_cast<int>(A.size());
  parallel_for(static_cast<std::size_t>(V.rows()), [&](std::size_t b, std::size_t e) {
    for (auto i = static_cast<Eigen::Index>(b); i < static_cast<Eigen::Index>(e); ++i) {
      Affine34 M = Affine34::Zero();
      for (int j = 0; j < nj; ++j) {
        const double w = W(i, j);
        if (w != 0.0) M += w * A[j];
      }
      out.row(i) = (M.leftCols<3>() * V.row(i).transpose() + M.col(3)).transpose();
    }
  });
  return out;
}

MatX3d posed_joints(const std::vector<Affine34>& G) {
  MatX3d P(static_cast<Eigen::Index>(G.size()), 3);
  for (size_t j = 0; j < G.size(); ++j) P.row(static_cast<Eigen::Index>(j)) = G[j].col(3).transpose();
  return P;
}

}  // namespace gg::body
