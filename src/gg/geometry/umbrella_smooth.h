// Umbrella (uniform Laplacian) smoothing with fixed vertices: each free vertex moves to the mean
// of its edge neighbours, all at once, `passes` times. Relaxes a mesh's interior while its
// boundary (or any chosen vertices) stays in place; a regular grid's interior is a fixed point.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/connectivity.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

// V #V by 3; connectivity of the mesh's faces; fixed: #V flags (kept where they are). Vertices
// without neighbours stay put too. Returns the smoothed #V by 3 positions.
MatX3d umbrella_smooth(const Eigen::Ref<const MatX3d>& V, const Connectivity& connectivity,
                       const std::vector<bool>& fixed, int passes);

}  // namespace gg
