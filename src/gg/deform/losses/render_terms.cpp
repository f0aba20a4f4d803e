#include "gg/deform/losses/render_terms.h"

#include "gg/core/errors.h"

namespace gg {

MultiViewRenderTerm::MultiViewRenderTerm(const Eigen::Ref<const MatX3i>& F,
                                         const RenderLossOptions& options,
                                         std::vector<TargetView> bank)
    : WeightedLossTerm("2d", LossDomain::kPositions), loss_(F, options), bank_(std::move(bank)) {
  if (bank_.empty()) throw InvalidInputError("2d term: no guide views");
}

double MultiViewRenderTerm::unweighted(const LossState& state, MatX3d* grad, LossLog&) {
  if (!state.rng) throw InvalidInputError("2d term: needs a random stream to draw its views");
  std::vector<TargetView> targets;
  for (int k = 0; k < loss_.options().views; ++k) {
    targets.push_back(bank_[std::size_t(state.rng->next() % bank_.size())]);
  }
  return loss_.value_and_grad(state.V, targets, grad);
}

SilhouetteTerm::SilhouetteTerm(const Eigen::Ref<const MatX3i>& F, const RenderLossOptions& options,
                               const Camera& camera, RenderImage mask)
    : WeightedLossTerm("sil", LossDomain::kPositions),
      loss_(F, options),
      camera_(camera),
      mask_(std::move(mask)) {}

double SilhouetteTerm::unweighted(const LossState& state, MatX3d* grad, LossLog&) {
  return loss_.silhouette_loss(state.V, camera_, mask_, grad);
}

}  // namespace gg
