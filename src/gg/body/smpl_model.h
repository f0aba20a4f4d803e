// SMPL-family body models (SMPL, SMPL+H, SMPL-X, ...) read from .npz files: template, shape and
// pose blend shapes, joint regressor, skin weights and kinematic tree, evaluated with exactly SMPL's
// formulas (shape blend, joint regression, Rodrigues, pose correctives from R - I, LBS).
#pragma once

#include <filesystem>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "gg/body/skeleton.h"
#include "gg/mesh/tri_mesh.h"

namespace gg::body {

struct SmplModel {
  MatX3d v_template;             // #V by 3
  Eigen::MatrixXd shapedirs;     // 3#V by #B: row 3i+k is coordinate k of vertex i
  Eigen::MatrixXd posedirs;      // 3#V by 9(#J-1) (may have 0 columns: no pose correctives)
  Eigen::SparseMatrix<double, Eigen::RowMajor> J_regressor;  // #J by #V
  Eigen::MatrixXd weights;       // #V by #J
  std::vector<int> parents;      // #J, parents[0] = -1, parents[j] < j
  MatX3i F;                      // #F by 3

  int num_vertices() const { return static_cast<int>(v_template.rows()); }
  int num_joints() const { return static_cast<int>(parents.size()); }
  int num_betas() const { return static_cast<int>(shapedirs.cols()); }
};

// Reads v_template, shapedirs, posedirs, J_regressor, weights, kintree_table and f. Throws
// InvalidInputError naming the file and array when one is missing or has the wrong shape.
SmplModel load_smpl_npz(const std::filesystem::path& path);

struct SmplOutput {
  MatX3d V;       // #V by 3 posed vertices
  MatX3d J_rest;  // #J by 3 joints of the shaped rest body
  MatX3d J;       // #J by 3 posed joints
};

// betas: up to num_betas() values (missing ones are 0, extra ones are an error); pose: #J
// axis-angle vectors (root first; the root's is the global orientation); translation added last.
SmplOutput smpl_forward(const SmplModel& model, const Eigen::Ref<const Eigen::VectorXd>& betas,
                        const std::vector<Eigen::Vector3d>& pose,
                        const Eigen::Vector3d& translation = Eigen::Vector3d::Zero());

// The model's skeleton in the rest pose of `betas` (joint names j0, j1, ... unless the archive is
// an SMPL model with 24 joints, whose standard names are used).
Skeleton smpl_skeleton(const SmplModel& model, const Eigen::Ref<const Eigen::VectorXd>& betas);

}  // namespace gg::body
