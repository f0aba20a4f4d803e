// Where the deformation of a fine template starts when a coarser copy of it was deformed first
// (DeformConfig::coarse_mesh_faces): the fine vertices carried along by the coarse deformation,
// and the per-face Jacobians of that map, which the Poisson solve turns back into the same shape.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Inputs:  V  #V by 3 fine rest positions, F #F by 3 its faces
//          C  #C by 3 coarse rest positions (same frame, near the fine surface), CF its faces
//          D  #C by 3 the coarse mesh deformed
// Returns  #V by 3: each fine vertex taken to its closest point on its nearest coarse face (among
//          the faces whose centroids are nearest it, the closest of those facing the same way —
//          normals less than about 70° apart — or of all of them when none does), in the same
//          barycentric coordinates on the deformed face, plus its offset from that point mapped by
//          the face's affine map (face_affine_maps). The result is continuous across coarse edges,
//          points beyond a coarse boundary keep their offset to it, D = C gives back V and a
//          similarity of C (rotation, uniform scale, translation) the same similarity of V, both
//          to rounding.
MatX3d carry_through_coarse(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                            const Eigen::Ref<const MatX3d>& C, const Eigen::Ref<const MatX3i>& CF,
                            const Eigen::Ref<const MatX3d>& D);

// The affine map of each face from its rest shape (rows of R) to its deformed shape (rows of D):
// M (r_j - r_0) = d_j - d_0 on both edges and M n_R = sqrt(a_D / a_R) n_D (unit normals n, areas
// a), so a similarity's own matrix on every face. A degenerate rest face gets the identity. #F
// matrices.
std::vector<Eigen::Matrix3d> face_affine_maps(const Eigen::Ref<const MatX3d>& R, const Eigen::Ref<const MatX3d>& D,
                                              const Eigen::Ref<const MatX3i>& F);

// The same maps as JacobianDeformer's unknowns: a 3#F by 3 stack of the transposed blocks, so that
// JacobianDeformer(R, F).solve(face_jacobians(R, D, F), t) reproduces D up to a translation
// wherever D is a continuous piecewise-linear map of R.
Eigen::MatrixXd face_jacobians(const Eigen::Ref<const MatX3d>& R, const Eigen::Ref<const MatX3d>& D,
                               const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
