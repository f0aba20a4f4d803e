// Welding of coincident positions for analysis. Exported meshes are often split at UV seams (the
// same position stored twice); topology is analysed on the welded positions while the stored mesh
// stays untouched, so results can be mapped back through WeldResult::map.
#pragma once

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct WeldResult {
  MatX3d V;             // #W by 3 welded positions (each the position of its lowest original vertex)
  MatX3i F;             // #F by 3 faces re-indexed into V (same face order as the input)
  Eigen::VectorXi map;  // #V_in: original vertex -> welded vertex
  int num_merged = 0;   // #V_in - #W
};

// Merges vertices closer than tol * (bounding-box diagonal) (tol = 0: exact equality only).
// Welded vertices are numbered in order of their first original vertex, so the result is
// deterministic. Each vertex joins the lowest-numbered earlier representative within the
// distance (no transitive chaining). Expected O(n) through a spatial hash.
WeldResult weld_positions(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                          double tol = 1e-7);

}  // namespace gg
