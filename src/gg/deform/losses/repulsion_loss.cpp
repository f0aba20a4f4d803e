#include "gg/deform/losses/repulsion_loss.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/deform/losses/loss_helpers.h"
#include "gg/mesh/connectivity.h"
#include "gg/geometry/nearest_points.h"

namespace gg {

RepulsionLoss::RepulsionLoss(const Eigen::Ref<const MatX3d>& V0, const Eigen::Ref<const MatX3i>& F,
                             const RepulsionLossOptions& options)
    : WeightedLossTerm("repel", LossDomain::kPositions),
      V0_(V0),
      radius_(options.radius), rest_factor_(options.rest_factor), skin_(options.skin) {
  if (!(skin_ > 0.0)) throw InvalidInputError("repulsion loss: the candidate skin must be positive");
  if (V0.rows() == 0) throw InvalidInputError("repulsion loss: empty template");
  loss_detail::check_faces(F, V0.rows(), "repulsion loss");
  if (radius_ <= 0.0) {
    const auto E = build_connectivity(F, int(V0.rows())).E;
    double sum = 0.0;
    for (Eigen::Index e = 0; e < E.rows(); ++e) sum += (V0.row(E(e, 0)) - V0.row(E(e, 1))).norm();
    radius_ = E.rows() > 0 ? sum / double(E.rows()) : 0.0;
  }
  if (!(radius_ > 0.0)) throw InvalidInputError("repulsion loss: the radius must be positive");
}

namespace {

// Squared distance as nanoflann's L2_Simple_Adaptor sums it (query i, point j), so that a pair
// from a candidate list passes the radius test exactly when a fresh KD-tree search returns it.
inline double squared_distance(const Eigen::Ref<const MatX3d>& V, int i, int j) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double d = V(i, k) - V(j, k);
    d2 += d * d;
  }
  return d2;
}

// Whether a list built at B with radius (1 + skin) r still holds every pair closer than r at V.
// The motion since B is split into an affine part and a residual, V_k = B_k M + c + e_k: a pair
// left out of the list had |B_i - B_j| >= (1 + skin) r, so now
//   |V_i - V_j| >= sigma_min(M) (1 + skin) r - |e_i| - |e_j|,
// and the list is valid while that bound is at least r. Taking out the affine part keeps lists
// valid while the garment moves, turns or grows as a whole (which moves every vertex by far more
// than it changes the distances between close ones).
bool list_still_valid(const MatX3d& B, const Eigen::Ref<const MatX3d>& V, double r, double skin) {
  const Eigen::Index n = B.rows();
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
  if (n >= 4) {
    // Least squares [B 1] X = V through the 4 by 4 normal equations.
    Eigen::Matrix4d N;
    N.topLeftCorner<3, 3>() = B.transpose() * B;
    const Eigen::RowVector3d s = B.colwise().sum();
    N.block<1, 3>(3, 0) = s;
    N.block<3, 1>(0, 3) = s.transpose();
    N(3, 3) = double(n);
    Eigen::Matrix<double, 4, 3> R;
    R.topRows<3>() = B.transpose() * V;
    R.row(3) = V.colwise().sum();
    const Eigen::Matrix<double, 4, 3> X = N.ldlt().solve(R);
    if (X.allFinite()) {
      M = X.topRows<3>();
      c = X.row(3);
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(M.transpose() * M, Eigen::EigenvaluesOnly);
  const double sigma_min = std::sqrt(std::max(0.0, eig.eigenvalues().minCoeff()));
  const double e_max = std::sqrt((V - ((B * M).rowwise() + c)).rowwise().squaredNorm().maxCoeff());
  // A relative margin for the rounding of the distances compared.
  return sigma_min * (1.0 + skin) * r - 2.0 * e_max >= r * (1.0 + 1e-9);
}

}  // namespace

double RepulsionLoss::evaluate(const Eigen::Ref<const MatX3d>& V, MatX3d* grad, int* num_pairs,
                               RepulsionCandidates* candidates) const {
  if (V.rows() != V0_.rows()) {
    throw InvalidInputError(fmt::format("repulsion loss: {} vertices, template has {}", V.rows(), V0_.rows()));
  }
  const double r = radius_, rest = rest_factor_ * radius_;
  std::vector<std::pair<int, int>> fresh;
  const std::vector<std::pair<int, int>>* near = &fresh;
  if (candidates) {
    RepulsionCandidates& c = *candidates;
    const bool valid = c.built_at.rows() == V.rows() && list_still_valid(c.built_at, V, r, skin_);
    if (!valid) {
      c.pairs = NearestPoints(V).pairs_within((1.0 + skin_) * r);
      std::erase_if(c.pairs, [&](const std::pair<int, int>& p) {
        return (V0_.row(p.first) - V0_.row(p.second)).norm() <= rest;
      });
      c.built_at = V;
      ++c.builds;
    }
    near = &c.pairs;
  } else {
    fresh = NearestPoints(V).pairs_within(r);
  }
  const double inv_n = 1.0 / double(V.rows());
  if (grad) grad->setZero(V.rows(), 3);
  double e = 0.0;
  int pairs = 0;
  for (const auto& [i, j] : *near) {
    // A candidate list holds pairs up to (1 + skin) r: the fresh search's radius test first.
    if (candidates && !(squared_distance(V, i, j) < r * r)) continue;
    if (!candidates && (V0_.row(i) - V0_.row(j)).norm() <= rest) continue;
    const Eigen::RowVector3d diff = V.row(i) - V.row(j);
    const double d = diff.norm();
    if (d >= r) continue;
    const double t = 1.0 - d / r;
    e += t * t;
    ++pairs;
    if (grad && d > 0.0) {
      const Eigen::RowVector3d g = (-2.0 * t / (r * d)) * diff * inv_n;
      grad->row(i) += g;
      grad->row(j) -= g;
    }
  }
  if (num_pairs) *num_pairs = pairs;
  return e * inv_n;
}

}  // namespace gg
