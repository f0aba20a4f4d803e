// Opening term: keeps each opening of the garment (neck, sleeves, hem, waist — a boundary loop)
// from pinching shut. The guide mesh is watertight, so the guide -> mesh Chamfer pulls rims
// inward to cover the guide's caps; the loop count and perimeter survive that, the area does not.
// The term therefore watches the isoperimetric-like ratio of each loop,
//
//   r(loop) = area / perimeter^2,  area = |sum_i p_i x p_{i+1}| / 2  (vector area of the polygon),
//                                  perimeter = sum_i |p_{i+1} - p_i|   (indices cyclic)
//
// which is scale-free (a translated, rotated, uniformly scaled opening keeps it) and drops to 0 as
// the opening is squeezed into a slit. With r0 the template's ratio of each loop:
//
//   one-sided (default): E = mean_loops max(0, 1 - r/r0)^2
//   two-sided:           E = mean_loops (r/r0 - 1)^2
//
// One-sided is the default because openings may legitimately become rounder or wider than the
// template's (a flared hem, a wide neckline) — only pinching is a failure. No loops: E = 0.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/deform/loss_term.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

struct OpeningLossOptions {
  bool one_sided = true;
};

// area / perimeter^2 of one closed polygon (0 when the perimeter is 0).
double opening_ratio(const Eigen::Ref<const MatX3d>& V, const std::vector<int>& loop);

// A LossTerm named "open" over positions.
class OpeningLoss : public WeightedLossTerm {
 public:
  bool draws_random() const override { return false; }
  // V0 #V by 3 template positions; loops: ordered vertex cycles (the closing edge back to the
  // first vertex is implied). Throws InvalidInputError for a loop with fewer than 3 vertices, an
  // out-of-range index, or a loop whose template ratio is 0 (a degenerate opening).
  OpeningLoss(const Eigen::Ref<const MatX3d>& V0, std::vector<std::vector<int>> loops,
              const OpeningLossOptions& options = {});

  // V #V by 3. If grad != nullptr it is resized to #V by 3 and set to dE/dV.
  double evaluate(const Eigen::Ref<const MatX3d>& V, MatX3d* grad) const;

  double unweighted(const LossState& state, MatX3d* grad, LossLog&) override {
    return evaluate(state.V, grad);
  }

  // r/r0 of every loop at V (1 at the template), for reporting.
  Eigen::VectorXd relative_ratios(const Eigen::Ref<const MatX3d>& V) const;
  const Eigen::VectorXd& template_ratios() const { return r0_; }

 private:
  Eigen::Index num_vertices_ = 0;
  std::vector<std::vector<int>> loops_;
  OpeningLossOptions options_;
  Eigen::VectorXd r0_;
};

}  // namespace gg
