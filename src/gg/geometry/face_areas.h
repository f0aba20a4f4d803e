// Per-face triangle areas: the weights of every area-weighted sum over faces (the Poisson
// system of the Jacobian deformer, mass matrices, sampling).
#pragma once

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Inputs:  V  #V by 3 vertex positions
//          F  #F by 3 triangles, indices into V (not checked here: callers validate meshes)
// Returns  #F vector of non-negative areas (0 for degenerate triangles).
Eigen::VectorXd face_areas(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
