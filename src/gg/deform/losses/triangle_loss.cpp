#include "gg/deform/losses/triangle_loss.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/core.h>
#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/deform/losses/loss_helpers.h"

namespace gg {

TriangleLoss::TriangleLoss(const Eigen::Ref<const MatX3d>& V0, const Eigen::Ref<const MatX3i>& F,
                           const TriangleLossOptions& options)
    : WeightedLossTerm("triag", LossDomain::kPositions),
      options_(options),
      num_vertices_(V0.rows()) {
  loss_detail::check_faces(F, V0.rows(), "triangle_loss");
  if (!(options.tau >= 0.0)) {
    throw InvalidInputError(fmt::format("triangle_loss: tau must be >= 0, got {}", options.tau));
  }
  const auto E = loss_detail::unique_edges(F);
  std::vector<Eigen::Index> keep_e;
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    const double l = (V0.row(E(e, 0)) - V0.row(E(e, 1))).norm();
    if (l > 0.0 && std::isfinite(l)) keep_e.push_back(e);
  }
  E_.resize(static_cast<Eigen::Index>(keep_e.size()), 2);
  l0_.resize(E_.rows());
  for (std::size_t i = 0; i < keep_e.size(); ++i) {
    const Eigen::Index r = static_cast<Eigen::Index>(i);
    E_.row(r) = E.row(keep_e[i]);
    l0_(r) = (V0.row(E_(r, 0)) - V0.row(E_(r, 1))).norm();
  }
  std::vector<Eigen::Index> keep_f;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d a = V0.row(F(f, 0)), b = V0.row(F(f, 1)), c = V0.row(F(f, 2));
    const double area2 = (b - a).cross(c - a).norm();
    if (area2 > 0.0 && std::isfinite(area2)) keep_f.push_back(f);
  }
  F_.resize(static_cast<Eigen::Index>(keep_f.size()), 3);
  n0_.resize(F_.rows(), 3);
  A0_.resize(F_.rows());
  for (std::size_t i = 0; i < keep_f.size(); ++i) {
    const Eigen::Index r = static_cast<Eigen::Index>(i);
    F_.row(r) = F.row(keep_f[i]);
    const Eigen::RowVector3d a = V0.row(F_(r, 0)), b = V0.row(F_(r, 1)), c = V0.row(F_(r, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a);
    A0_(r) = 0.5 * n.norm();
    n0_.row(r) = n.normalized();
  }
  if (E_.rows() == 0 || F_.rows() == 0) {
    throw InvalidInputError("triangle_loss: the template has no non-degenerate triangle");
  }
}

TriangleLossValue TriangleLoss::evaluate(const Eigen::Ref<const MatX3d>& V, MatX3d* grad) const {
  if (V.rows() != num_vertices_) {
    throw InvalidInputError(fmt::format("triangle_loss: {} vertices given, the template has {}",
                                        V.rows(), num_vertices_));
  }
  const Eigen::Index m = E_.rows(), k = F_.rows();
  const double tau = options_.tau;

  // Edge ratios and the closed-form inverse scale t* = sum rho / sum rho^2.
  Eigen::VectorXd l(m), rho(m);
  for (Eigen::Index e = 0; e < m; ++e) {
    l(e) = (V.row(E_(e, 0)) - V.row(E_(e, 1))).norm();
    rho(e) = l(e) / l0_(e);
  }
  const double s1 = rho.sum(), s2 = rho.squaredNorm();
  const double t = s2 > 0.0 ? s1 / s2 : 0.0;  // all edges collapsed: no scale, t = 0

  TriangleLossValue out;
  out.scale = t > 0.0 ? 1.0 / t : 0.0;
  out.edge = (t * rho.array() - 1.0).square().mean();

  // Signed areas along the template normals.
  Eigen::VectorXd P(k), h(k);
  double dEa_dt = 0.0;
  double sum_h2 = 0.0;
  for (Eigen::Index f = 0; f < k; ++f) {
    const Eigen::RowVector3d a = V.row(F_(f, 0)), b = V.row(F_(f, 1)), c = V.row(F_(f, 2));
    P(f) = 0.5 * n0_.row(f).dot((b - a).cross(c - a));
    const double af = P(f) * t * t / A0_(f);
    h(f) = std::max(0.0, tau - af);
    if (h(f) > 0.0) {
      ++out.num_penalised_faces;
      sum_h2 += h(f) * h(f);
      dEa_dt += -4.0 / static_cast<double>(k) * h(f) * P(f) * t / A0_(f);
    }
  }
  out.area = sum_h2 / static_cast<double>(k);

  if (grad) {
    grad->setZero(num_vertices_, 3);
    if (s2 > 0.0) {
      for (Eigen::Index e = 0; e < m; ++e) {
        if (!(l(e) > 0.0)) continue;  // zero-length edge: the length is not differentiable
        const double dE_drho = 2.0 / static_cast<double>(m) * (t * rho(e) - 1.0) * t +
                               dEa_dt * (1.0 - 2.0 * t * rho(e)) / s2;
        const Eigen::RowVector3d d = (V.row(E_(e, 0)) - V.row(E_(e, 1))) / (l(e) * l0_(e));
        grad->row(E_(e, 0)) += dE_drho * d;
        grad->row(E_(e, 1)) -= dE_drho * d;
      }
    }
    for (Eigen::Index f = 0; f < k; ++f) {
      if (!(h(f) > 0.0)) continue;
      const double dE_dP = -2.0 / static_cast<double>(k) * h(f) * t * t / A0_(f);
      const Eigen::RowVector3d a = V.row(F_(f, 0)), b = V.row(F_(f, 1)), c = V.row(F_(f, 2));
      const Eigen::RowVector3d n0 = n0_.row(f);
      // P = n0 . ((b-a) x (c-a)) / 2
      const Eigen::RowVector3d gb = 0.5 * (c - a).cross(n0);
      const Eigen::RowVector3d gc = 0.5 * n0.cross(b - a);
      grad->row(F_(f, 1)) += dE_dP * gb;
      grad->row(F_(f, 2)) += dE_dP * gc;
      grad->row(F_(f, 0)) -= dE_dP * (gb + gc);
    }
  }
  return out;
}

}  // namespace gg
