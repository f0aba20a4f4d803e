#include "gg/deform/losses/chamfer_term.h"

#include "gg/core/errors.h"
#include "gg/geometry/sample_surface.h"

namespace gg {

ChamferTerm::ChamferTerm(const Eigen::Ref<const MatX3d>& G, const Eigen::Ref<const MatX3i>& GF,
                         const Eigen::Ref<const MatX3i>& F, const ChamferTermOptions& options,
                         std::vector<bool> protected_faces)
    : LossTerm("chamfer", LossDomain::kPositions, {"cd", "cdrev"}),
      G_(G),
      GF_(GF),
      F_(F),
      options_(options) {
  if (options.mesh_samples < 1 || options.guide_samples < 1 || options.guide_resample_every < 0 ||
      options.mesh_resample_every < 1) {
    throw InvalidInputError("chamfer term: sample counts must be positive and guide_resample_every >= 0, mesh_resample_every >= 1");
  }
  chamfer_.set_protected_faces(std::move(protected_faces));
}

double ChamferTerm::value_and_gradient(const LossState& state, MatX3d* grad, LossLog& log) {
  if (!state.rng) throw InvalidInputError("chamfer term: needs a random stream for its samples");
  const double w_cd = state.weight("cd"), w_cdrev = state.weight("cdrev");
  const int every = options_.guide_resample_every;
  if (evaluations_ == 0 || (every > 0 && evaluations_ % every == 0)) {
    const SurfaceSamples gs = sample_surface(G_, GF_, options_.guide_samples, *state.rng);
    chamfer_.set_guide_points(gs.points);
  }
  if (evaluations_ % options_.mesh_resample_every == 0) {
    mesh_samples_ = sample_surface(state.V, F_, options_.mesh_samples, *state.rng);
  }
  ++evaluations_;
  const ChamferValue cv = chamfer_.evaluate(state.V, F_, mesh_samples_, {w_cd, w_cdrev}, grad, &hints_);
  log["cd"] = cv.forward;
  log["cdrev"] = cv.reverse;
  log["skipped"] = cv.num_skipped;
  return w_cd * cv.forward + w_cdrev * cv.reverse;
}

}  // namespace gg
