// Per-vertex unit normals: the area-weighted sum of the normals of the faces around each vertex,
// normalised. What smooth shading and texel back-projection use.
#pragma once

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Inputs:  V  #V by 3 vertex positions
//          F  #F by 3 triangles, indices into V
// Returns  #V by 3 unit normals, each the normalised sum of (v1-v0)x(v2-v0) over its faces (the
//          cross product's length is twice the area: area weighting). Vertices no face uses, or
//          whose face normals cancel, get the zero row.
MatX3d vertex_normals(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
