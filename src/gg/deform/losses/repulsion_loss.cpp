#include "gg/deform/losses/repulsion_loss.h"

#include <cmath>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/deform/losses/loss_helpers.h"
#include "gg/geometry/nearest_points.h"

namespace gg {

RepulsionLoss::RepulsionLoss(const Eigen::Ref<const MatX3d>& V0, const Eigen::Ref<const MatX3i>& F,
                             const RepulsionLossOptions& options)
    : WeightedLossTerm("repel", LossDomain::kPositions),
      V0_(V0),
      radius_(options.radius), rest_factor_(options.rest_factor) {
  if (V0.rows() == 0) throw InvalidInputError("repulsion loss: empty template");
  loss_detail::check_faces(F, V0.rows(), "repulsion loss");
  if (radius_ <= 0.0) {
    const auto E = loss_detail::unique_edges(F);
    double sum = 0.0;
    for (Eigen::Index e = 0; e < E.rows(); ++e) sum += (V0.row(E(e, 0)) - V0.row(E(e, 1))).norm();
    radius_ = E.rows() > 0 ? sum / double(E.rows()) : 0.0;
  }
  if (!(radius_ > 0.0)) throw InvalidInputError("repulsion loss: the radius must be positive");
}

double RepulsionLoss::evaluate(const Eigen::Ref<const MatX3d>& V, MatX3d* grad, int* num_pairs) const {
  if (V.rows() != V0_.rows()) {
    throw InvalidInputError(fmt::format("repulsion loss: {} vertices, template has {}", V.rows(), V0_.rows()));
  }
  const double r = radius_, rest = rest_factor_ * radius_;
  const std::vector<std::pair<int, int>> near = NearestPoints(V).pairs_within(r);
  const double inv_n = 1.0 / double(V.rows());
  if (grad) grad->setZero(V.rows(), 3);
  double e = 0.0;
  int pairs = 0;
  for (const auto& [i, j] : near) {
    if ((V0_.row(i) - V0_.row(j)).norm() <= rest) continue;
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
