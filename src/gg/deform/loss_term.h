// The one interface of every term of the deformation objective. A term has a name (its key in
// logs and timings), one or more weights looked up by name (DeformConfig::weights, with any
// schedule applied), a domain (vertex positions V or the per-face Jacobians J) and one method,
// value_and_gradient. The optimiser (DeformObjective) is a loop over terms, so a new term — an
// image embedding, a distortion energy, a body term — plugs in by deriving from LossTerm (or
// WeightedLossTerm) and being added to the objective; nothing else changes.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gg/core/rng.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

// What a term is a function of. Position terms see V = solve(J, t); the objective pulls their
// gradient back to (J, t) through the Poisson solve's adjoint. Jacobian terms see J directly.
enum class LossDomain { kPositions, kJacobians };

// Weights by name, each optionally multiplied by a schedule of the iteration (the Chamfer decay).
class LossWeights {
 public:
  LossWeights() = default;
  explicit LossWeights(std::map<std::string, double> base) : base_(std::move(base)) {}
  void set(const std::string& name, double weight) { base_[name] = weight; }
  // multiplier(iteration) scales `name`'s weight; replaces an earlier schedule for that name.
  void set_schedule(const std::string& name, std::function<double(int)> multiplier);
  // base(name) * schedule(iteration), or base(name) without a schedule; 0 for unknown names.
  double at(const std::string& name, int iteration) const;
  double base(const std::string& name) const;

 private:
  std::map<std::string, double> base_;
  std::map<std::string, std::function<double(int)>> schedule_;
};

// What a term sees at one evaluation: the current positions and Jacobians (consistent with each
// other: V = solve(J, t)), the iteration, the run's random stream (terms that draw samples or
// views take them from it, in the order the terms are evaluated, so a run is reproducible from
// its seed) and the weights. A caller evaluating a term on its own (a test) may leave `J` empty,
// `rng` null (terms that need one throw) and `weights` null (every weight is then 1).
struct LossState {
  Eigen::Ref<const MatX3d> V;            // #V by 3, the shared (normalised) frame
  Eigen::Ref<const Eigen::MatrixXd> J;   // 3#F by 3 blocks in the JacobianDeformer layout
  int iteration = 0;
  Rng* rng = nullptr;
  const LossWeights* weights = nullptr;

  double weight(const std::string& name) const {
    return weights ? weights->at(name, iteration) : 1.0;
  }
};

// Numbers a term reports for one evaluation: its unweighted value under each weight name, plus
// any diagnostics (e.g. "skipped" guide samples, the edge "scale").
using LossLog = std::map<std::string, double>;

class LossTerm {
 public:
  // weight_names: the weights this term reads; empty means {name}.
  LossTerm(std::string name, LossDomain domain, std::vector<std::string> weight_names = {});
  virtual ~LossTerm();
  LossTerm(const LossTerm&) = delete;
  LossTerm& operator=(const LossTerm&) = delete;

  const std::string& name() const { return name_; }
  LossDomain domain() const { return domain_; }
  const std::vector<std::string>& weight_names() const { return weight_names_; }
  // True when any of the term's weights is positive at state.iteration; the objective skips
  // inactive terms (they cost nothing and are not logged).
  bool active(const LossState& state) const;

  // The term's WEIGHTED contribution E = sum_c w_c E_c, w_c = state.weight(c) over
  // weight_names(). When grad is not null it is resized to #V by 3 (kPositions) or 3#F by 3
  // (kJacobians) and set to dE/dV or dE/dJ. The unweighted E_c go into `log` under their weight
  // names, with any diagnostics. Throws InvalidInputError on inputs of the wrong shape.
  virtual double value_and_gradient(const LossState& state, MatX3d* grad, LossLog& log) = 0;

  // Whether value_and_gradient draws from state.rng. The objective evaluates the terms that do
  // one after the other in their order (so a run's random stream does not depend on timing) and
  // the others concurrently with them; a term that does not draw and keeps no state shared with
  // other terms may say false. Default true.
  virtual bool draws_random() const { return true; }

 private:
  std::string name_;
  LossDomain domain_;
  std::vector<std::string> weight_names_;
};

// A term with a single weight named like the term, whose kernel computes the unweighted value:
// value_and_gradient returns w * E and w * dE/dx, and logs E under the term's name.
class WeightedLossTerm : public LossTerm {
 public:
  WeightedLossTerm(std::string name, LossDomain domain) : LossTerm(std::move(name), domain) {}
  double value_and_gradient(const LossState& state, MatX3d* grad, LossLog& log) final;

 protected:
  // Unweighted E and dE/dx (grad may be null; otherwise resized by the implementation).
  // Diagnostics other than the value itself may be written to `log`.
  virtual double unweighted(const LossState& state, MatX3d* grad, LossLog& log) = 0;
};

}  // namespace gg
