// L_triag: keeps the deformed triangles well shaped. An edge-length regulariser relative to the
// template's edges up to one global scale (so the garment may grow or shrink as a whole), plus a
// barrier-like penalty on triangles whose signed area falls toward zero or below (folds).
//
// With template edge lengths l0_e, current lengths l_e, rho_e = l_e / l0_e, and the global
// scale s = 1/t:
//
//   E_edge(V) = min_s mean_e ((l_e - s l0_e) / (s l0_e))^2 = mean_e (t* rho_e - 1)^2,
//               t* = sum_e rho_e / sum_e rho_e^2          (closed-form minimiser, s* = 1/t*)
//   E_area(V) = mean_f max(0, tau - a_f)^2,   a_f = (n_f . n0_f) / (s*^2 A0_f)
//   E_triag   = E_edge + E_area
//
// n_f = (v1 - v0) x (v2 - v0) / 2 is the current vector area of face f, n0_f the template's unit
// normal and A0_f its area, so a_f is the face's signed area relative to its scaled rest area,
// measured along the template normal: 1 at the template (and at any scaled and translated copy),
// negative once the face has flipped. tau = 0.1 penalises faces that shrink below 10% of their
// scaled rest area and, more strongly, inverted ones. Because the sign is taken along the
// template normal, a face rotated by more than acos(tau) (about 84 degrees) away from its
// template orientation is penalised as well; similarity transforms with smaller rotations cost
// nothing. Means run over the template's non-degenerate edges and faces only.
//
// Gradient: E_edge is minimised over s, so (envelope theorem) its gradient with s* held fixed is
// exact; E_area depends on s* too and is differentiated through t*(rho) in full.
#pragma once

#include <Eigen/Core>

#include "gg/deform/loss_term.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

struct TriangleLossOptions {
  double tau = 0.1;  // area fraction below which a triangle is penalised
};

struct TriangleLossValue {
  double edge = 0.0;            // E_edge
  double area = 0.0;            // E_area
  double scale = 1.0;           // s*, the best-fit global scale of the edges
  int num_penalised_faces = 0;  // faces with a_f < tau
  double total() const { return edge + area; }
};

// A LossTerm named "triag" over positions (E_triag; the best-fit scale s* is logged as "scale").
class TriangleLoss : public WeightedLossTerm {
 public:
  bool draws_random() const override { return false; }
  // V0 #V by 3 template positions, F #F by 3. Throws InvalidInputError on out-of-range faces or a
  // template with no edge of positive length or no face of positive area.
  TriangleLoss(const Eigen::Ref<const MatX3d>& V0, const Eigen::Ref<const MatX3i>& F,
               const TriangleLossOptions& options = {});

  // V #V by 3. If grad != nullptr it is resized to #V by 3 and set to dE_triag/dV.
  TriangleLossValue evaluate(const Eigen::Ref<const MatX3d>& V, MatX3d* grad) const;
  double unweighted(const LossState& state, MatX3d* grad, LossLog& log) override {
    const TriangleLossValue v = evaluate(state.V, grad);
    log["scale"] = v.scale;
    return v.total();
  }

 private:
  TriangleLossOptions options_;
  Eigen::Index num_vertices_ = 0;
  Eigen::Matrix<int, Eigen::Dynamic, 2> E_;  // non-degenerate template edges
  Eigen::VectorXd l0_;                       // their template lengths
  MatX3i F_;                                 // non-degenerate template faces
  MatX3d n0_;                                // their template unit normals
  Eigen::VectorXd A0_;                       // their template areas
};

}  // namespace gg
