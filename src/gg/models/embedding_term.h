// The paper's image-embedding loss L_E as a deformation term ("embed"): K views of the deforming
// mesh and of the guide, rendered with the same cameras by the differentiable rasterizer
// (gg/render/mesh_renderer.h), are embedded by a TorchScript image encoder and compared by cosine
// distance. The gradient runs through the encoder (autograd), the renderer's backward and, in the
// objective, the Poisson solve into the Jacobians.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "gg/deform/deform.h"
#include "gg/deform/loss_term.h"
#include "gg/models/image_encoder.h"
#include "gg/render/camera.h"
#include "gg/render/mesh_renderer.h"

namespace gg {

struct EmbeddingTermOptions {
  int views = 4;            // K views per evaluation, drawn from the bank
  int size = 256;           // render size (then resized to the encoder's input size)
  int bank = 24;            // guide views rendered and embedded once, at construction
  std::uint64_t seed = 1;   // the bank's cameras (sample_cameras)
  RenderOptions render;     // shading, background, antialiasing (as the 2d term)
  CameraSamplerOptions cameras;  // width/height are overridden by `size`
};

// A LossTerm "embed" over positions. Each evaluation draws `views` bank views (uniformly, with
// replacement, from state.rng), renders the mesh in their cameras (shade replicated to RGB) and
// returns w * mean_k (1 - cos(enc(render_k), enc(guide_k))), logging the unweighted mean cosine
// distance under "embed".
class EmbeddingTerm : public LossTerm {
 public:
  // encoder: shared with the caller, used by one term at a time. F: #F by 3 faces of the deforming
  // mesh; G, GF: the guide (same frame). Renders and embeds the bank of guide views.
  EmbeddingTerm(std::shared_ptr<ImageEncoder> encoder, const Eigen::Ref<const MatX3i>& F,
                const Eigen::Ref<const MatX3d>& G, const Eigen::Ref<const MatX3i>& GF,
                const EmbeddingTermOptions& options = {});

  // Needs state.rng (InvalidInputError otherwise).
  double value_and_gradient(const LossState& state, MatX3d* grad, LossLog& log) override;

  // The unweighted loss over the given bank views (indices into bank_cameras()), with dE/dV
  // (#V by 3) when grad is not null: what value_and_gradient evaluates for its draw.
  double loss(const Eigen::Ref<const MatX3d>& V, const std::vector<int>& views, MatX3d* grad);

  // The images the encoder sees for V in the given bank views (RGB, options.size square).
  std::vector<RenderImage> render(const Eigen::Ref<const MatX3d>& V, const std::vector<int>& views);

  const std::vector<Camera>& bank_cameras() const { return cameras_; }
  const Eigen::MatrixXd& guide_embeddings() const { return guide_; }  // bank by D
  const EmbeddingTermOptions& options() const { return options_; }

 private:
  std::shared_ptr<ImageEncoder> encoder_;
  EmbeddingTermOptions options_;
  std::vector<Camera> cameras_;
  Eigen::MatrixXd guide_;
  std::vector<MeshRenderer> renderers_;  // one per concurrent view
};

// A TermFactory for deform_to_guide: one EmbeddingTerm with the run's 2D settings (views =
// config.views, size = config.view_size, bank cameras from config.seed).
TermFactory embedding_term_factory(std::shared_ptr<ImageEncoder> encoder);

}  // namespace gg
