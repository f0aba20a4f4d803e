// The cotangent Laplacian: the stiffness matrix of piecewise-linear functions, i.e. the Hessian of
// the Dirichlet energy ½ Σ_f area_f |grad phi|² on face f.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Inputs:  V  #V by 3 vertex positions
//          F  #F by 3 triangles, indices into V
// Returns  L  #V by #V sparse, symmetric, POSITIVE SEMIDEFINITE:
//            L = Gᵀ A G   (G = grad(V, F), A = diag of face areas, each repeated 3 times),
//          which is the classic cotangent formula
//            L_ij = -½ (cot α_ij + cot β_ij)  for an edge ij,   L_ii = -Σ_{j≠i} L_ij,
//          α, β the angles opposite the edge. Rows sum to zero; the kernel holds the functions
//          constant on each connected component.
// SIGN: this is the negative of igl::cotmatrix, which is negative semidefinite.
// Degenerate (zero-area) faces contribute nothing.
Eigen::SparseMatrix<double> cotmatrix(const Eigen::Ref<const MatX3d>& V,
                                      const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
