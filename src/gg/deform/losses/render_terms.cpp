#include "gg/deform/losses/render_terms.h"

#include "gg/core/errors.h"

namespace gg {

MultiViewRenderTerm::MultiViewRenderTerm(const Eigen::Ref<const MatX3i>& F,
                                         const RenderLossOptions& options,
                                         std::vector<TargetView> bank,
                                         std::vector<TargetView> coarse_bank)
    : WeightedLossTerm("2d", LossDomain::kPositions),
      loss_(F, options),
      bank_(std::move(bank)),
      coarse_bank_(std::move(coarse_bank)),
      coarse_(!coarse_bank_.empty()) {
  if (bank_.empty()) throw InvalidInputError("2d term: no guide views");
  if (!coarse_bank_.empty() && coarse_bank_.size() != bank_.size())
    throw InvalidInputError("2d term: the coarse bank must have one view per view of the bank");
}

void MultiViewRenderTerm::use_coarse(bool coarse) {
  if (coarse && coarse_bank_.empty()) throw InvalidInputError("2d term: no coarse guide views");
  coarse_ = coarse;
}

void MultiViewRenderTerm::set_coarse_views(int views) {
  if (views < 0) throw InvalidInputError("2d term: coarse views must be >= 0");
  coarse_views_ = views;
}

double MultiViewRenderTerm::unweighted(const LossState& state, MatX3d* grad, LossLog&) {
  if (!state.rng) throw InvalidInputError("2d term: needs a random stream to draw its views");
  std::vector<const TargetView*> targets;
  const int views = coarse_ && coarse_views_ > 0 ? coarse_views_ : loss_.options().views;
  for (int k = 0; k < views; ++k) {
    const std::size_t i = std::size_t(state.rng->next() % bank_.size());
    targets.push_back(coarse_ ? &coarse_bank_[i] : &bank_[i]);
  }
  return loss_.value_and_grad_refs(state.V, targets, grad);
}

SilhouetteTerm::SilhouetteTerm(const Eigen::Ref<const MatX3i>& F, const RenderLossOptions& options,
                               const Camera& camera, RenderImage mask)
    : WeightedLossTerm("sil", LossDomain::kPositions),
      loss_(F, options),
      camera_(camera),
      mask_(std::move(mask)) {}

double SilhouetteTerm::unweighted(const LossState& state, MatX3d* grad, LossLog& log) {
  double iou = 0.0;
  const double e = loss_.silhouette_loss(state.V, camera_, mask_, grad, &iou);
  log["sil_iou"] = iou;
  return e;
}

}  // namespace gg
