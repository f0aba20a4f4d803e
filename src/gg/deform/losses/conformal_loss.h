// Distortion regulariser on the per-face Jacobians: scale-tolerant but angle-preserving, so a
// garment may stretch (a sleeve twice as long) without its triangles turning into slivers.
// The MIPS / conformal energy of the deformation restricted to each template face's plane:
//
//   M_f = J_fᵀ B_f            (3 by 2: the deformation Jacobian on the face's tangent basis B_f)
//   E_f = |M_f|_F^2 / sqrt(det(M_fᵀ M_f)) - 2  =  s1/s2 + s2/s1 - 2   (s = singular values)
//   E   = sum_f A_f E_f / sum_f A_f
//
// E_f = 0 exactly when the face is mapped by a similarity (any scale), grows without bound as the
// face degenerates; dE/dM_f = (2 M_f - a M_f adj(C_f) / d) / sqrt(d), with C_f = M_fᵀ M_f,
// a = tr C_f, d = det C_f, and dE/dJ_f = B_f (dE/dM_f)ᵀ.
#pragma once

#include <Eigen/Core>

#include "gg/deform/loss_term.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

// Per-face orthonormal tangent bases of a mesh: rows 3f..3f+2, columns 0..1 hold B_f (3 by 2),
// the first along the edge v0 -> v1. Returned as 3#F by 2.
Eigen::MatrixXd face_tangent_bases(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F);

// J: 3#F by 3 in the JacobianDeformer layout (block = transpose of the deformation Jacobian);
// bases: 3#F by 2 from face_tangent_bases of the template; face_areas: #F, non-negative, positive
// sum. Faces with det(C_f) <= 1e-14 (collapsed) count with d = 1e-14. grad (may be null):
// resized to 3#F by 3, dE/dJ. Throws InvalidInputError on mismatched sizes.
double conformal_loss(const Eigen::Ref<const Eigen::MatrixXd>& J,
                      const Eigen::Ref<const Eigen::MatrixXd>& bases,
                      const Eigen::Ref<const Eigen::VectorXd>& face_areas, Eigen::MatrixXd* grad);

// Re-linearises the energy around the shape of J: returns bases B'_f = B_f (M_fᵀ M_f)^(-1/2),
// M_f = J_fᵀ B_f, so that conformal_loss(J, B', ...) = 0 and measures distortion relative to the
// faces as they are in J (the MIPS energy of the map from that shape to the new one). Collapsed
// faces (det(M_fᵀ M_f) <= 1e-14) keep their basis.
Eigen::MatrixXd rest_bases(const Eigen::Ref<const Eigen::MatrixXd>& J,
                           const Eigen::Ref<const Eigen::MatrixXd>& bases);

// The same as a LossTerm named "conf" over the Jacobians, with the template's tangent bases and
// face areas fixed at construction. With rest_every = K > 0 the rest shape follows the run: at
// the first evaluation of every iteration that is a positive multiple of K the bases are
// re-linearised around that evaluation's J (rest_bases), so the term resists fast shearing but
// lets a long stretch spread over the whole garment instead of piling up in a few rings.
class ConformalLoss : public WeightedLossTerm {
 public:
  ConformalLoss(const Eigen::Ref<const MatX3d>& V0, const Eigen::Ref<const MatX3i>& F,
                Eigen::VectorXd face_areas, int rest_every = 0);
  // Iterations at which the rest shape was last updated (-1: never, the template).
  int rest_iteration() const { return rest_iteration_; }

 protected:
  double unweighted(const LossState& state, MatX3d* grad, LossLog& log) override;

 private:
  Eigen::MatrixXd bases_;
  Eigen::VectorXd areas_;
  Eigen::MatrixXd g_;
  int rest_every_ = 0;
  int rest_iteration_ = -1;
};

}  // namespace gg
