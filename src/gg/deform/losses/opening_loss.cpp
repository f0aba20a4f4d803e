#include "gg/deform/losses/opening_loss.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <fmt/core.h>
#include <Eigen/Geometry>

#include "gg/core/errors.h"

namespace gg {
namespace {

// r = area / perimeter^2 of the loop; if dr != nullptr, (*dr)[i] = dr/dp_i (loop order).
double loop_ratio(const Eigen::Ref<const MatX3d>& V, const std::vector<int>& loop,
                  std::vector<Eigen::RowVector3d>* dr) {
  const std::size_t n = loop.size();
  // Vector area about the centroid (the same value as about the origin, better conditioned).
  Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
  for (int v : loop) c += V.row(v);
  c /= static_cast<double>(n);
  Eigen::RowVector3d S = Eigen::RowVector3d::Zero();
  double per = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::RowVector3d p = V.row(loop[i]) - c, q = V.row(loop[(i + 1) % n]) - c;
    S += p.cross(q);
    per += (q - p).norm();
  }
  const double s = S.norm();
  const double area = 0.5 * s;
  if (!(per > 0.0)) {
    if (dr) dr->assign(n, Eigen::RowVector3d::Zero());
    return 0.0;
  }
  const double r = area / (per * per);
  if (dr) {
    dr->assign(n, Eigen::RowVector3d::Zero());
    const Eigen::RowVector3d shat =
        s > 0.0 ? Eigen::RowVector3d(S / s) : Eigen::RowVector3d::Zero();
    const double ca = 1.0 / (per * per), cp = -2.0 * area / (per * per * per);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::RowVector3d pm = V.row(loop[(i + n - 1) % n]), p = V.row(loop[i]),
                               pp = V.row(loop[(i + 1) % n]);
      const Eigen::RowVector3d da = 0.5 * shat.cross(pm - pp);
      Eigen::RowVector3d dp = Eigen::RowVector3d::Zero();
      const double lm = (p - pm).norm(), lp = (pp - p).norm();
      if (lm > 0.0) dp += (p - pm) / lm;
      if (lp > 0.0) dp -= (pp - p) / lp;
      (*dr)[i] = ca * da + cp * dp;
    }
  }
  return r;
}

}  // namespace

double opening_ratio(const Eigen::Ref<const MatX3d>& V, const std::vector<int>& loop) {
  if (loop.empty()) return 0.0;
  return loop_ratio(V, loop, nullptr);
}

OpeningLoss::OpeningLoss(const Eigen::Ref<const MatX3d>& V0, std::vector<std::vector<int>> loops,
                         const OpeningLossOptions& options)
    : WeightedLossTerm("open", LossDomain::kPositions),
      num_vertices_(V0.rows()), loops_(std::move(loops)), options_(options) {
  r0_.resize(static_cast<Eigen::Index>(loops_.size()));
  for (std::size_t l = 0; l < loops_.size(); ++l) {
    const auto& loop = loops_[l];
    if (loop.size() < 3) {
      throw InvalidInputError(
          fmt::format("opening_loss: loop {} has {} vertices, at least 3 needed", l, loop.size()));
    }
    for (int v : loop) {
      if (v < 0 || v >= num_vertices_) {
        throw InvalidInputError(
            fmt::format("opening_loss: loop {} references vertex {}, but there are {} vertices", l,
                        v, num_vertices_));
      }
    }
    const double r0 = loop_ratio(V0, loop, nullptr);
    if (!(r0 > 0.0) || !std::isfinite(r0)) {
      throw InvalidInputError(
          fmt::format("opening_loss: loop {} encloses no area in the template", l));
    }
    r0_(static_cast<Eigen::Index>(l)) = r0;
  }
}

double OpeningLoss::evaluate(const Eigen::Ref<const MatX3d>& V, MatX3d* grad) const {
  if (V.rows() != num_vertices_) {
    throw InvalidInputError(fmt::format("opening_loss: {} vertices given, the template has {}",
                                        V.rows(), num_vertices_));
  }
  if (grad) grad->setZero(num_vertices_, 3);
  if (loops_.empty()) return 0.0;
  const double inv_l = 1.0 / static_cast<double>(loops_.size());
  double e = 0.0;
  std::vector<Eigen::RowVector3d> dr;
  for (std::size_t l = 0; l < loops_.size(); ++l) {
    const double r0 = r0_(static_cast<Eigen::Index>(l));
    const double r = loop_ratio(V, loops_[l], grad ? &dr : nullptr);
    double dE_dr = 0.0;
    if (options_.one_sided) {
      const double g = std::max(0.0, 1.0 - r / r0);
      e += g * g;
      dE_dr = -2.0 * g / r0;
    } else {
      const double g = r / r0 - 1.0;
      e += g * g;
      dE_dr = 2.0 * g / r0;
    }
    if (grad && dE_dr != 0.0) {
      for (std::size_t i = 0; i < loops_[l].size(); ++i) {
        grad->row(loops_[l][i]) += (inv_l * dE_dr) * dr[i];
      }
    }
  }
  return e * inv_l;
}

Eigen::VectorXd OpeningLoss::relative_ratios(const Eigen::Ref<const MatX3d>& V) const {
  Eigen::VectorXd out(static_cast<Eigen::Index>(loops_.size()));
  for (std::size_t l = 0; l < loops_.size(); ++l) {
    out(static_cast<Eigen::Index>(l)) =
        loop_ratio(V, loops_[l], nullptr) / r0_(static_cast<Eigen::Index>(l));
  }
  return out;
}

}  // namespace gg
