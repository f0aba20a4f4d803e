// Repulsion between parts of the garment that are apart in the template (the front and back
// layers, a sleeve and the torso): the Chamfer and render terms can pull them into each other,
// which a cloth simulator cannot untangle. Vertex pairs closer than r now whose template distance
// exceeds rest_factor·r are pushed apart:
//
//   E(V) = (1/#V) Σ_{(i,j) ∈ P} (1 − d_ij / r)²,   P = { i < j : d_ij = ‖v_i − v_j‖ < r,
//                                                         ‖v0_i − v0_j‖ > rest_factor·r }
//
// r defaults to the template's mean edge length. The pair set is found anew at every call
// (KD-tree over the current vertices) and held fixed for the gradient, which is exact almost
// everywhere: dE/dv_i = −(2/#V) Σ_j (1 − d_ij/r) (v_i − v_j) / (r d_ij).
//
// Candidate lists (a Verlet list): an optimiser moves the vertices a little per iteration, so a
// RepulsionCandidates object keeps the pairs that are far apart in the template and closer than
// (1 + skin)·r at the positions V_b where the list was built. While no vertex has moved more than
// skin·r/2 from V_b, every pair closer than r now is in the list (d_b ≤ d + |Δv_i| + |Δv_j|), so
// the list gives exactly the pair set, order and sums of a fresh search; otherwise it is rebuilt.
// The motion is measured after taking out its best-fitting affine part (the bound in the .cpp),
// so moving or scaling the whole garment does not force rebuilds.
#pragma once

#include <utility>
#include <vector>

#include "gg/deform/loss_term.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

struct RepulsionLossOptions {
  double radius = 0.0;       // 0: the template's mean edge length
  double rest_factor = 2.0;  // pairs closer than this many radii in the template are neighbours
  double skin = 1.0;         // candidate lists (RepulsionCandidates) hold pairs within (1 + skin)·r
};

// The candidate pairs of one RepulsionLoss, kept between calls (see the header comment). Any
// state is valid: a list built for other positions, or for another vertex count, is rebuilt.
struct RepulsionCandidates {
  MatX3d built_at;                         // V_b
  std::vector<std::pair<int, int>> pairs;  // i < j, sorted, far apart in the template
  long builds = 0;                         // how often the list was (re)built
};

// A LossTerm named "repel" over positions.
class RepulsionLoss : public WeightedLossTerm {
 public:
  bool draws_random() const override { return false; }
  // V0 #V by 3 template positions, F #F by 3 (only used for the mean edge length). Throws
  // InvalidInputError on an empty template or a non-positive radius.
  RepulsionLoss(const Eigen::Ref<const MatX3d>& V0, const Eigen::Ref<const MatX3i>& F,
                const RepulsionLossOptions& options = {});
  // V #V by 3. If grad != nullptr it is resized to #V by 3 and set to dE/dV. `num_pairs` (when
  // not null) receives the number of repelled pairs.
  // With `candidates` (not null) the pairs come from that list, rebuilt when needed; the result
  // is the same as without it, bit for bit.
  double evaluate(const Eigen::Ref<const MatX3d>& V, MatX3d* grad, int* num_pairs = nullptr,
                  RepulsionCandidates* candidates = nullptr) const;
  // The term keeps its own candidate list across iterations.
  double unweighted(const LossState& state, MatX3d* grad, LossLog&) override {
    return evaluate(state.V, grad, nullptr, &candidates_);
  }
  double radius() const { return radius_; }

 private:
  MatX3d V0_;
  double radius_ = 0.0;
  double rest_factor_ = 2.0;
  double skin_ = 1.0;
  RepulsionCandidates candidates_;
};

}  // namespace gg
