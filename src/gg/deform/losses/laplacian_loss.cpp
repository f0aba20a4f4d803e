#include "gg/deform/losses/laplacian_loss.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/core.h>
#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/deform/losses/loss_helpers.h"
#include "gg/geometry/cotmatrix.h"

namespace gg {
namespace {

// Cotangent weights (cot a_ij + cot b_ij)/2 per edge of E, from the template: the off-diagonal
// entries of the (positive semidefinite) cotangent matrix, negated.
std::vector<double> cotangent_weights(const Eigen::Ref<const MatX3d>& V,
                                      const Eigen::Ref<const MatX3i>& F,
                                      const Eigen::Matrix<int, Eigen::Dynamic, 2>& E) {
  const Eigen::SparseMatrix<double> C = cotmatrix(V, F);
  std::vector<double> w(static_cast<std::size_t>(E.rows()), 0.0);
  for (Eigen::Index e = 0; e < E.rows(); ++e) w[static_cast<std::size_t>(e)] = -C.coeff(E(e, 0), E(e, 1));
  return w;
}

}  // namespace

LaplacianLoss::LaplacianLoss(const Eigen::Ref<const MatX3d>& V0, const Eigen::Ref<const MatX3i>& F,
                             const LaplacianLossOptions& options)
    : WeightedLossTerm("lap", LossDomain::kPositions), V0_(V0), options_(options) {
  const Eigen::Index nv = V0.rows();
  loss_detail::check_faces(F, nv, "laplacian_loss");
  const auto E = loss_detail::unique_edges(F);
  double total = 0.0;
  for (Eigen::Index e = 0; e < E.rows(); ++e) total += (V0.row(E(e, 0)) - V0.row(E(e, 1))).norm();
  if (E.rows() == 0 || !(total > 0.0) || !std::isfinite(total)) {
    throw InvalidInputError("laplacian_loss: the template has no edges of positive length");
  }
  ebar_ = total / static_cast<double>(E.rows());

  std::vector<double> w(static_cast<std::size_t>(E.rows()), 1.0);
  std::vector<double> wsum(static_cast<std::size_t>(nv), 0.0);
  std::vector<int> degree(static_cast<std::size_t>(nv), 0);
  if (options.weights == LaplacianWeights::kCotangent) w = cotangent_weights(V0, F, E);
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    for (int s = 0; s < 2; ++s) {
      wsum[static_cast<std::size_t>(E(e, s))] += w[static_cast<std::size_t>(e)];
      ++degree[static_cast<std::size_t>(E(e, s))];
    }
  }
  // Rows whose cotangent weights are not positive in sum use uniform weights instead.
  std::vector<bool> uniform_row(static_cast<std::size_t>(nv), false);
  for (Eigen::Index i = 0; i < nv; ++i) {
    const std::size_t is = static_cast<std::size_t>(i);
    if (!(wsum[is] > 1e-12 * degree[is])) {
      uniform_row[is] = true;
      wsum[is] = degree[is];
    }
  }
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<std::size_t>(2 * E.rows() + nv));
  for (Eigen::Index i = 0; i < nv; ++i) {
    if (degree[static_cast<std::size_t>(i)] > 0) trip.emplace_back(i, i, 1.0);
  }
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    for (int s = 0; s < 2; ++s) {
      const int i = E(e, s), j = E(e, 1 - s);
      const std::size_t is = static_cast<std::size_t>(i);
      const double wij = uniform_row[is] ? 1.0 : w[static_cast<std::size_t>(e)];
      trip.emplace_back(i, j, -wij / wsum[is]);
    }
  }
  L_.resize(nv, nv);
  L_.setFromTriplets(trip.begin(), trip.end());
  Lt_ = L_.transpose();
}

double LaplacianLoss::evaluate(const Eigen::Ref<const MatX3d>& V, MatX3d* grad) const {
  if (V.rows() != V0_.rows()) {
    throw InvalidInputError(fmt::format("laplacian_loss: {} vertices given, the template has {}",
                                        V.rows(), V0_.rows()));
  }
  const double nv = static_cast<double>(V.rows());
  const double scale = 1.0 / (nv * ebar_ * ebar_);
  MatX3d LX;
  if (options_.on_displacement) {
    LX = L_ * (V - V0_);
  } else {
    LX = L_ * V;
  }
  if (grad) *grad = (2.0 * scale) * (Lt_ * LX);
  return scale * LX.squaredNorm();
}

}  // namespace gg
