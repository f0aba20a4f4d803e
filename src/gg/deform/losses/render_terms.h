// The image terms of the deformation objective, both built on RenderLoss2D (gg/render): "2d",
// L1 between renders of the deforming mesh and a bank of guide renders (K views drawn from the
// bank per evaluation), and "sil", L1 between the mesh's antialiased alpha in the input image's
// camera and the garment mask.
#pragma once

#include <vector>

#include "gg/deform/loss_term.h"
#include "gg/render/render_loss_2d.h"

namespace gg {

// A LossTerm named "2d" over positions. Every evaluation draws options.views targets from the
// bank (uniformly, with replacement, from state.rng) and returns
// RenderLoss2D::value_and_grad over them.
class MultiViewRenderTerm : public WeightedLossTerm {
 public:
  // F: #F by 3 faces of the deforming mesh; bank: guide renders (TargetView, at least one).
  // coarse_bank: empty, or renders of the same cameras at a smaller size, used instead of `bank`
  // while use_coarse(true) (coarse to fine; the draws from the random stream are the same).
  MultiViewRenderTerm(const Eigen::Ref<const MatX3i>& F, const RenderLossOptions& options,
                      std::vector<TargetView> bank, std::vector<TargetView> coarse_bank = {});

  // Switches between the coarse and the full-size bank (true needs a coarse bank). Starts coarse
  // when there is one.
  void use_coarse(bool coarse);
  bool coarse() const { return coarse_; }
  // Views drawn per evaluation while coarse (0 = options.views).
  void set_coarse_views(int views);

 protected:
  // Needs state.rng (InvalidInputError otherwise).
  double unweighted(const LossState& state, MatX3d* grad, LossLog& log) override;

 private:
  RenderLoss2D loss_;
  std::vector<TargetView> bank_, coarse_bank_;
  bool coarse_ = false;
  int coarse_views_ = 0;
};

// A LossTerm named "sil" over positions: RenderLoss2D::silhouette_loss against `mask`
// (1 channel, camera.width x camera.height, values in [0, 1]) in `camera`. Logs the silhouette
// IoU of the render against the mask as the diagnostic "sil_iou" (the convergence stop reads it).
class SilhouetteTerm : public WeightedLossTerm {
 public:
  bool draws_random() const override { return false; }
  SilhouetteTerm(const Eigen::Ref<const MatX3i>& F, const RenderLossOptions& options,
                 const Camera& camera, RenderImage mask);

 protected:
  double unweighted(const LossState& state, MatX3d* grad, LossLog& log) override;

 private:
  RenderLoss2D loss_;
  Camera camera_;
  RenderImage mask_;
};

}  // namespace gg
