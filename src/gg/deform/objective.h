// The deformation objective as a function of the optimisation variables (J, t): a weighted sum of
// LossTerms. Position terms are evaluated at V = solve(J, t) and their gradients pulled back
// through the Poisson solve's adjoint (one back-substitution for all of them together); Jacobian
// terms are added directly. Every term is timed and logged under its name.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gg/deform/jacobian_deformer.h"
#include "gg/deform/loss_term.h"

namespace gg {

class DeformObjective {
 public:
  // The deformer must outlive the objective.
  DeformObjective(const JacobianDeformer& deformer, LossWeights weights);

  // Terms are evaluated in the order they were added (that order fixes how they consume the
  // random stream, and the floating-point summation order of the total).
  void add(std::unique_ptr<LossTerm> term);
  const std::vector<std::unique_ptr<LossTerm>>& terms() const { return terms_; }
  LossWeights& weights() { return weights_; }
  const LossWeights& weights() const { return weights_; }

  // P: 3#F+1 by 3, the Jacobian blocks (rows 0..3#F-1) and the translation (last row).
  // V: deformer.solve(J, t) for that P (the optimiser has it already for its divergence check).
  // Returns E(J, t) = sum over active terms of their weighted values at `iteration`. When grad_P
  // is not null it is resized to 3#F+1 by 3 and set to dE/dP. `log` receives every active
  // term's unweighted values and diagnostics. rng: the run's random stream (see LossState).
  double value_and_gradient(const Eigen::Ref<const Eigen::MatrixXd>& P,
                            const Eigen::Ref<const MatX3d>& V, int iteration, Rng& rng,
                            Eigen::MatrixXd* grad_P, LossLog& log);
  // The same, solving for V first.
  double value_and_gradient(const Eigen::Ref<const Eigen::MatrixXd>& P, int iteration, Rng& rng,
                            Eigen::MatrixXd* grad_P, LossLog& log);

  // Wall seconds so far per term name (position terms overlap in time: see value_and_gradient), plus "backward" (the adjoint solve) and anything recorded
  // with add_seconds (set-up work of the terms, e.g. "guide_views").
  const std::map<std::string, double>& seconds() const { return seconds_; }
  void add_seconds(const std::string& name, double s) { seconds_[name] += s; }

 private:
  const JacobianDeformer& deformer_;
  LossWeights weights_;
  std::vector<std::unique_ptr<LossTerm>> terms_;
  std::map<std::string, double> seconds_;
  MatX3d grad_V_, g_;
  // Per-term results of one evaluation (position terms run concurrently; see the .cpp).
  std::vector<MatX3d> term_grads_;
  std::vector<LossLog> term_logs_;
  std::vector<double> term_values_, term_seconds_;
};

}  // namespace gg
