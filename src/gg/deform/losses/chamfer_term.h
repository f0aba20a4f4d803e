// The Chamfer term of the deformation objective: surface samples on the deforming mesh drawn every
// `mesh_resample_every` evaluations, on the guide every `guide_resample_every` (drawn
// from the run's random stream, guide first; the guide does not move, so its KD-tree is rebuilt
// only when its samples change), then
// ChamferLoss with the two directions weighted separately ("cd" mesh -> guide, "cdrev" guide ->
// mesh; both follow the Chamfer schedule when the objective's weights carry one).
#pragma once

#include "gg/deform/loss_term.h"
#include "gg/deform/losses/chamfer_loss.h"

namespace gg {

struct ChamferTermOptions {
  int mesh_samples = 8000;
  int guide_samples = 8000;
  // Guide samples (and their KD-tree) are drawn anew every this many evaluations; 0 = only once.
  int guide_resample_every = 1;
  // Mesh samples (faces and barycentric coordinates; their points follow V) are drawn anew every
  // this many evaluations. The previous evaluation's nearest neighbours seed the searches.
  int mesh_resample_every = 1;
  // Sample counts while use_coarse(true) (coarse to fine; 0 = the full counts). A guide drawn
  // once gives the coarse phase the first coarse_guide_samples of its samples.
  int coarse_mesh_samples = 0;
  int coarse_guide_samples = 0;
};

// A LossTerm named "chamfer" over positions with the weights "cd" and "cdrev"; logs both
// unweighted directions and "skipped" (guide samples left out by the opening protection).
class ChamferTerm : public LossTerm {
 public:
  // G, GF: the guide mesh (copied) in the frame of the positions; F: the deforming mesh's faces.
  // protected_faces: see ChamferLoss::set_protected_faces (empty = no protection).
  ChamferTerm(const Eigen::Ref<const MatX3d>& G, const Eigen::Ref<const MatX3i>& GF,
              const Eigen::Ref<const MatX3i>& F, const ChamferTermOptions& options = {},
              std::vector<bool> protected_faces = {});

  // Needs state.rng (InvalidInputError otherwise).
  double value_and_gradient(const LossState& state, MatX3d* grad, LossLog& log) override;

  // Switches between the coarse and the full sample counts (starts coarse when the options give
  // coarse counts). The next evaluation draws its mesh samples anew.
  void use_coarse(bool coarse);
  bool coarse() const { return coarse_; }

 private:
  void draw_guide(const LossState& state);

  MatX3d G_;
  MatX3i GF_, F_;
  ChamferTermOptions options_;
  ChamferLoss chamfer_, coarse_chamfer_;  // the second: the coarse subset of a guide drawn once
  bool coarse_ = false, redraw_mesh_ = false;
  bool coarse_subset_ = false;  // coarse_chamfer_ holds a subset of a guide drawn once
  long evaluations_ = 0;
  SurfaceSamples mesh_samples_;
  ChamferHints hints_;
};

}  // namespace gg
