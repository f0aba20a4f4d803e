// Per-face unit normals, oriented by the right-hand rule on the triangle's vertex order (so a
// counter-clockwise triangle seen from outside has an outward normal).
#pragma once

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Inputs:  V  #V by 3 vertex positions
//          F  #F by 3 triangles, indices into V
// Returns  #F by 3 unit normals (v1-v0)x(v2-v0)/|.|; a degenerate triangle (zero area) gets the
//          zero row, so callers can detect it instead of propagating NaN.
MatX3d face_normals(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
