// The elastic energies of the cloth (the potentials the XPBD constraints minimise), each as a value
// with its gradient beside it, and the per-element constraint functions the solver projects:
// edge length and the signed dihedral angle of a hinge.
#pragma once

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"
#include "gg/sim/cloth_model.h"

namespace gg::sim {

// Signed dihedral angle of the hinge (a, b, c, d) (see ClothModel::H): the angle from the normal
// n1 of face (a, b, c) to the normal n2 of face (b, a, d) about the edge direction b - a, in
// (-pi, pi]: atan2((n1 x n2) . e/|e|, n1 . n2); 0 when flat, negative when face 2 folds toward
// the side n1 points to. grad (optional, 3 by 4): d theta / d(a, b, c, d) as columns (Bridson et
// al. 2003); left zero for degenerate hinges.
double dihedral_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      const Eigen::Vector3d& d, Eigen::Matrix<double, 3, 4>* grad = nullptr);

// Stretch energy sum_e 1/2 k A_e ((l_e - l0_e) / l0_e)^2 (J), k = stretch stiffness (N/m).
// V: #V by 3 positions. grad (optional): #V by 3 dE/dV.
double stretch_energy(const Eigen::Ref<const MatX3d>& V, const ClothModel& model, double k,
                      MatX3d* grad = nullptr);

// Bending energy sum_h 1/2 k_b w_h (theta_h - theta0_h)^2 (J), k_b = bending stiffness (N m),
// w_h = ClothModel::hinge_weight, angle differences wrapped to (-pi, pi]. grad as above.
double bending_energy(const Eigen::Ref<const MatX3d>& V, const ClothModel& model, double k_b,
                      MatX3d* grad = nullptr);

// Wraps an angle difference to (-pi, pi].
double wrap_angle(double a);

}  // namespace gg::sim
