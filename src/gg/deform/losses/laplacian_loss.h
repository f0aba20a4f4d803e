// Laplacian smoothing term for the deformation. Applied to the displacement from the template by
// default, so it is zero at the template and does not shrink the garment (plain Laplacian
// smoothing of positions pulls every vertex toward its neighbours' centroid and shrinks it).
//
//   E(V) = (1/#V) * sum_i |(L X)_i|^2 / ebar^2,   X = V - V0 (displacement) or X = V (positions)
//
// L is the row-normalised graph Laplacian precomputed on the template,
//   (L X)_i = X_i - sum_j w_ij X_j / sum_j w_ij   over the edge neighbours j of i,
// with w_ij = 1 (uniform) or w_ij = (cot a_ij + cot b_ij)/2 (cotangent, at the template; rows
// whose cotangent weights do not sum to a positive value fall back to uniform). ebar is the
// template's mean edge length, which makes E scale-free. Vertices with no edges have zero rows.
// Gradient: dE/dV = 2/(#V ebar^2) * L^T L X.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "gg/deform/loss_term.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

enum class LaplacianWeights { kUniform, kCotangent };

struct LaplacianLossOptions {
  LaplacianWeights weights = LaplacianWeights::kUniform;
  bool on_displacement = true;  // false: the classic variant on raw positions (X = V)
};

// A LossTerm named "lap" over positions.
class LaplacianLoss : public WeightedLossTerm {
 public:
  bool draws_random() const override { return false; }
  // V0 #V by 3 template positions, F #F by 3 faces. Builds L once. Throws InvalidInputError on
  // out-of-range faces or a template without edges of positive length.
  LaplacianLoss(const Eigen::Ref<const MatX3d>& V0, const Eigen::Ref<const MatX3i>& F,
                const LaplacianLossOptions& options = {});

  // V #V by 3. If grad != nullptr it is resized to #V by 3 and set to dE/dV.
  double evaluate(const Eigen::Ref<const MatX3d>& V, MatX3d* grad) const;

  double unweighted(const LossState& state, MatX3d* grad, LossLog&) override {
    return evaluate(state.V, grad);
  }
  double mean_edge_length() const { return ebar_; }
  const Eigen::SparseMatrix<double, Eigen::RowMajor>& laplacian() const { return L_; }

 private:
  MatX3d V0_;
  LaplacianLossOptions options_;
  Eigen::SparseMatrix<double, Eigen::RowMajor> L_;
  Eigen::SparseMatrix<double, Eigen::RowMajor> Lt_;
  double ebar_ = 1.0;
};

}  // namespace gg
