// Regulariser that keeps the per-face Jacobians of the deformation close to the identity (where
// they start, so the term is 0 at the template):
//
//   E(J) = sum_f A_f |J_f - I|_F^2 / sum_f A_f,     dE/dJ_f = 2 A_f (J_f - I) / sum_f A_f
#pragma once

#include <Eigen/Core>

#include "gg/deform/loss_term.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

// J: 3#F by 3, rows 3f, 3f+1, 3f+2 hold the 3 by 3 Jacobian block of face f (the layout of
// JacobianDeformer; the term is the same for a block and its transpose). face_areas: #F weights
// (the template's face areas), non-negative with a positive sum. If grad != nullptr it is resized
// to 3#F by 3 and set to dE/dJ (same layout). Throws InvalidInputError on mismatched sizes or
// invalid weights.
double jacobian_identity_loss(const Eigen::Ref<const Eigen::MatrixXd>& J,
                              const Eigen::Ref<const Eigen::VectorXd>& face_areas,
                              Eigen::MatrixXd* grad);

// The same as a LossTerm named "jac" over the Jacobians (state.J), with the template's face areas
// fixed at construction.
class JacobianIdentityLoss : public WeightedLossTerm {
 public:
  explicit JacobianIdentityLoss(Eigen::VectorXd face_areas)
      : WeightedLossTerm("jac", LossDomain::kJacobians), areas_(std::move(face_areas)) {}

 protected:
  double unweighted(const LossState& state, MatX3d* grad, LossLog& log) override;

 private:
  Eigen::VectorXd areas_;
  Eigen::MatrixXd g_;
};

}  // namespace gg
