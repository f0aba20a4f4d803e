// The combinatorial (graph) Laplacian of a triangle mesh's edge graph: smoothing and
// regularisation that ignores the geometry, e.g. for the Laplacian loss on the template.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Inputs:  V  #V by 3 vertex positions (only the number of rows is used)
//          F  #F by 3 triangles, indices into V
// Returns  L  #V by #V sparse, symmetric, POSITIVE SEMIDEFINITE graph Laplacian D - Adj: each
//          undirected edge ij (counted once however many faces share it) gives L_ij = L_ji = -1,
//          and L_ii = the number of distinct neighbours of i (its valence). Rows sum to zero;
//          unreferenced vertices get an empty row.
Eigen::SparseMatrix<double> uniform_laplacian(const Eigen::Ref<const MatX3d>& V,
                                              const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
