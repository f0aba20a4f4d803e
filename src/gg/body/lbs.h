// Linear blend skinning with SMPL's formulas: Rodrigues rotations per joint, forward kinematics
// along the kinematic tree, and per-vertex blends of the joints' rest-to-posed transforms.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg::body {

using Affine34 = Eigen::Matrix<double, 3, 4>;

// Rotation matrix of the axis-angle vector r (angle |r| radians about r / |r|); identity for r = 0.
Eigen::Matrix3d rodrigues(const Eigen::Vector3d& r);

// World transforms G_j of every joint for local rotations R (#J, each relative to the parent) of a
// skeleton with rest joints J (#J by 3) and parents (parents[j] < j, -1 for the root):
//   G_root = [R_root | J_root],  G_j = G_parent(j) * [R_j | J_j - J_parent(j)].
std::vector<Affine34> forward_kinematics(const Eigen::Ref<const MatX3d>& J,
                                         const std::vector<int>& parents,
                                         const std::vector<Eigen::Matrix3d>& R);

// Skinning transforms A_j = G_j * [I | -J_j] (rest position to posed position of joint j's frame).
std::vector<Affine34> skinning_transforms(const Eigen::Ref<const MatX3d>& J,
                                          const std::vector<Affine34>& G);

// Posed vertices v_i' = sum_j W(i, j) A_j [v_i; 1].  V: #V by 3, W: #V by #J (rows sum to 1).
MatX3d linear_blend_skinning(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const Eigen::MatrixXd>& W,
                             const std::vector<Affine34>& A);

// Posed joint positions (the translations of G), #J by 3.
MatX3d posed_joints(const std::vector<Affine34>& G);

}  // namespace gg::body
