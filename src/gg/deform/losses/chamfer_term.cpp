#include "gg/deform/losses/chamfer_term.h"

#include <algorithm>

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
      options.mesh_resample_every < 1 || options.coarse_mesh_samples < 0 || options.coarse_guide_samples < 0) {
    throw InvalidInputError("chamfer term: sample counts must be positive (coarse counts >= 0) and guide_resample_every >= 0, mesh_resample_every >= 1");
  }
  coarse_ = options.coarse_mesh_samples > 0 || options.coarse_guide_samples > 0;
  coarse_chamfer_.set_protected_faces(protected_faces);
  chamfer_.set_protected_faces(std::move(protected_faces));
}

void ChamferTerm::use_coarse(bool coarse) {
  if (coarse != coarse_) redraw_mesh_ = true;
  coarse_ = coarse;
}

void ChamferTerm::draw_guide(const LossState& state) {
  const int full = options_.guide_samples;
  const int small = options_.coarse_guide_samples > 0 ? std::min(options_.coarse_guide_samples, full) : full;
  if (options_.guide_resample_every > 0) {
    // Drawn anew regularly: as many as the phase needs.
    chamfer_.set_guide_points(sample_surface(G_, GF_, coarse_ ? small : full, *state.rng).points);
    return;
  }
  const SurfaceSamples gs = sample_surface(G_, GF_, full, *state.rng);
  chamfer_.set_guide_points(gs.points);
  coarse_subset_ = small < full;
  if (coarse_subset_) coarse_chamfer_.set_guide_points(gs.points.topRows(small));
}

double ChamferTerm::value_and_gradient(const LossState& state, MatX3d* grad, LossLog& log) {
  if (!state.rng) throw InvalidInputError("chamfer term: needs a random stream for its samples");
  const double w_cd = state.weight("cd"), w_cdrev = state.weight("cdrev");
  const int every = options_.guide_resample_every;
  if (evaluations_ == 0 || (every > 0 && evaluations_ % every == 0)) draw_guide(state);
  if (redraw_mesh_ || evaluations_ % options_.mesh_resample_every == 0) {
    const int n = coarse_ && options_.coarse_mesh_samples > 0 ? options_.coarse_mesh_samples : options_.mesh_samples;
    mesh_samples_ = sample_surface(state.V, F_, n, *state.rng);
    redraw_mesh_ = false;
  }
  ++evaluations_;
  const ChamferLoss& loss = coarse_ && coarse_subset_ ? coarse_chamfer_ : chamfer_;
  const ChamferValue cv = loss.evaluate(state.V, F_, mesh_samples_, {w_cd, w_cdrev}, grad, &hints_);
  log["cd"] = cv.forward;
  log["cdrev"] = cv.reverse;
  log["skipped"] = cv.num_skipped;
  return w_cd * cv.forward + w_cdrev * cv.reverse;
}

}  // namespace gg
