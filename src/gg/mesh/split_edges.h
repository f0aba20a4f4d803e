// Midpoint edge splitting: chosen edges get a new vertex at their midpoint and every face around
// them is re-triangulated (one, two or three split edges: two, three or four triangles), with the
// faces' orientation kept. Used to cut triangles that join two boundary vertices across the
// interior (a mesh whose interior must not touch its rim).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/connectivity.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

struct EdgeSplit {
  MatX3d V;                   // the input vertices, then one midpoint per split edge (edge order)
  MatX3i F;                   // faces, the unsplit ones in their input order
  std::vector<int> midpoint;  // #E: the new vertex of each split edge, -1 for the others
};

// V #V by 3, F #F by 3 with its connectivity; split: #E flags over connectivity.E. Faces with
// two split edges are cut into a corner triangle and two more along the unsplit edge's side.
EdgeSplit split_edges(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                      const Connectivity& connectivity, const std::vector<bool>& split);

}  // namespace gg
