// Lumped (diagonal) mass matrices: the area each vertex stands for, used to turn per-vertex
// sums into area integrals (e.g. M⁻¹ L as a pointwise Laplace-Beltrami operator).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "gg/mesh/tri_mesh.h"

namespace gg {

enum class MassMatrixType {
  kBarycentric,  // each face gives a third of its area to each of its vertices
  kVoronoi,      // mixed Voronoi areas (Meyer et al. 2003): circumcentric cells for non-obtuse
                 // faces; an obtuse face gives half its area to the obtuse corner and a quarter
                 // to each other corner
};

// Inputs:  V     #V by 3 vertex positions
//          F     #F by 3 triangles, indices into V
//          type  how face areas are split among corners
// Returns  M     #V by #V diagonal sparse matrix with non-negative entries whose sum is the
//                total surface area (for both types); unreferenced vertices get 0.
Eigen::SparseMatrix<double> massmatrix(const Eigen::Ref<const MatX3d>& V,
                                       const Eigen::Ref<const MatX3i>& F,
                                       MassMatrixType type = MassMatrixType::kVoronoi);

}  // namespace gg
