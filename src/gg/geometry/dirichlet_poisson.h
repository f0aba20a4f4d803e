// The Poisson problem with zero Dirichlet boundary values on a triangle mesh, -Δh = f inside and
// h = 0 on the fixed vertices, in its Galerkin form K h = M f (K the cotangent matrix, M the
// Voronoi mass matrix) restricted to the free vertices. What silhouette inflation solves.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// V #V by 3, F #F by 3; fixed: #V flags (h = 0 there); f: #V right-hand side values. Returns #V
// values h (0 at the fixed vertices). Throws InvalidInputError when no vertex is free or sizes
// differ, SolverError when the reduced matrix is not positive definite (a free component with no
// fixed vertex) or the solve fails.
Eigen::VectorXd solve_dirichlet_poisson(const Eigen::Ref<const MatX3d>& V,
                                        const Eigen::Ref<const MatX3i>& F,
                                        const std::vector<bool>& fixed,
                                        const Eigen::Ref<const Eigen::VectorXd>& f);

}  // namespace gg
