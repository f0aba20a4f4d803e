#include "gg/deform/loss_term.h"

#include <algorithm>

namespace gg {

void LossWeights::set_schedule(const std::string& name, std::function<double(int)> multiplier) {
  schedule_[name] = std::move(multiplier);
}

double LossWeights::base(const std::string& name) const {
  const auto it = base_.find(name);
  return it == base_.end() ? 0.0 : it->second;
}

double LossWeights::at(const std::string& name, int iteration) const {
  const double w = base(name);
  const auto it = schedule_.find(name);
  return it == schedule_.end() || !it->second ? w : w * it->second(iteration);
}

LossTerm::LossTerm(std::string name, LossDomain domain, std::vector<std::string> weight_names)
    : name_(std::move(name)), domain_(domain), weight_names_(std::move(weight_names)) {
  if (weight_names_.empty()) weight_names_.push_back(name_);
}

LossTerm::~LossTerm() = default;

bool LossTerm::active(const LossState& state) const {
  return std::any_of(weight_names_.begin(), weight_names_.end(),
                     [&](const std::string& w) { return state.weight(w) > 0.0; });
}

double WeightedLossTerm::value_and_gradient(const LossState& state, MatX3d* grad, LossLog& log) {
  const double w = state.weight(name());
  const double e = unweighted(state, grad, log);
  log[name()] = e;
  if (grad) *grad *= w;
  return w * e;
}

}  // namespace gg
