// L_2D of the deformer: L1 between supervision renders of the deformed mesh and targets (renders
// of the guide from the same cameras), with its gradient w.r.t. the vertex positions; and the
// silhouette loss against a mask in a given camera, used to fit the input image.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/core/rng.h"
#include "gg/mesh/tri_mesh.h"
#include "gg/render/camera.h"
#include "gg/render/mesh_renderer.h"

namespace gg {

struct RenderLossOptions {
  int views = 4;              // cameras per iteration (used by sample_views)
  int size = 256;             // image width = height (used by sample_views)
  double alpha_weight = 1.0;  // weight of the alpha term relative to the RGB term
  RenderOptions render;       // shading, background, antialiasing
  CameraSamplerOptions cameras;  // width/height are overridden by `size`
};

class RenderLoss2D {
 public:
  // F: #F by 3 faces of the mesh being deformed (fixed during the optimisation).
  explicit RenderLoss2D(const Eigen::Ref<const MatX3i>& F, const RenderLossOptions& options = {});

  // options.views random cameras at options.size^2 (see sample_cameras).
  std::vector<Camera> sample_views(Rng& rng) const;

  // E = (1/K) sum_k [ mean over pixels and the 3 channels of |rgb_k - target_rgb_k|
  //                   + alpha_weight * mean over pixels of |alpha_k - target_alpha_k| ],
  // where view k is rendered with targets[k].camera. Writes dE/dV (#V by 3) when dE_dV is not
  // null. Views are processed in parallel and their gradients summed in view order, so the result
  // does not depend on the thread count. |x| has subgradient 0 at x = 0.
  double value_and_grad(const Eigen::Ref<const MatX3d>& V, const std::vector<TargetView>& targets,
                        MatX3d* dE_dV);
  // The same over targets held elsewhere (e.g. views drawn from a bank, which are not copied).
  double value_and_grad_refs(const Eigen::Ref<const MatX3d>& V,
                             const std::vector<const TargetView*>& targets, MatX3d* dE_dV);

  // E = mean over pixels of |alpha - mask| for a 1-channel mask of camera.width x camera.height
  // (values in [0, 1]). Writes dE/dV when grad is not null, and when iou is not null the IoU of
  // the pixels with alpha > 1/2 and those with mask > 1/2 (1 when both sets are empty).
  double silhouette_loss(const Eigen::Ref<const MatX3d>& V, const Camera& camera,
                         const RenderImage& mask, MatX3d* grad, double* iou = nullptr);

  const RenderLossOptions& options() const { return options_; }

 private:
  RenderLossOptions options_;
  std::vector<MeshRenderer> renderers_;  // one per concurrent view, sharing the topology
  std::vector<MatX3d> grads_;
  std::vector<std::vector<double>> d_images_;  // dE/d(shade, alpha) per view, kept between calls
};

}  // namespace gg
