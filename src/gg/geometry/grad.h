// The per-face gradient operator of piecewise-linear functions on a triangle mesh. It is the
// building block of the cotangent Laplacian (L = Gᵀ A G) and of the Jacobian deformer, whose
// unknowns are per-face 3×3 blocks in exactly this operator's layout.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Inputs:  V  #V by 3 vertex positions
//          F  #F by 3 triangles, indices into V
// Returns  G  3#F by #V sparse matrix, FACE-MAJOR stacking: row 3f+d holds the d-th coordinate
//          (d = 0,1,2 for x,y,z) of the gradient on face f. Note that this differs from libigl's
//          igl::grad, which stacks coordinate-major (all x rows, then all y rows, then all z).
//
// For a scalar field phi (#V vector), (G phi).segment<3>(3f) is the constant gradient of its
// linear interpolant on face f; it lies in the plane of the face and satisfies
// grad·(p_j - p_i) = phi_j - phi_i along every edge of the face.
//
// For a #V by 3 map Phi (e.g. deformed positions), (G Phi).block(3f, 0, 3, 3) is the 3×3 matrix
// whose column c is grad Phi_c on face f, i.e. the TRANSPOSE of the deformation Jacobian
// dPhi/dx (restricted to the face's tangent plane). In particular G V = I - n nᵀ on every face
// (the tangent projector), and a linear map x -> M x applied to V gives the blocks (I - n nᵀ) Mᵀ.
//
// Each face contributes 9 non-zeros: grad phi_i = n × e_i / (2 area), e_i the edge opposite
// vertex i taken counter-clockwise. Degenerate (zero-area) faces get all-zero rows.
Eigen::SparseMatrix<double> grad(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
