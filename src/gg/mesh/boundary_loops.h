// Boundary loops (openings) of a triangle mesh as ordered vertex cycles, with the perimeter and the
// area of each opening. The area is what tells an opening that stays open from one that closed to
// a slit while keeping its perimeter.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/connectivity.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

struct BoundaryLoop {
  // Vertex cycle (first vertex not repeated at the end), in the direction of the faces' own
  // orientation: each step i -> i+1 runs along a boundary edge the way its face traverses it.
  std::vector<int> vertices;
  double perimeter = 0;  // sum of the loop's edge lengths
  double area = 0;       // |vector area| = 0.5 * || sum_i p_i x p_{i+1} ||, the opening's area
  bool closed = true;    // false only on broken (non-manifold) boundaries where a walk got stuck
};

// Vector area of a closed polygon: 0.5 * sum_i p_i x p_{i+1} (independent of the origin).
Eigen::Vector3d polygon_vector_area(const Eigen::Ref<const MatX3d>& V, const std::vector<int>& loop);

// All boundary loops of (V, F). A boundary edge has exactly one face. At a vertex where two loops
// touch (a pinch point) the walk continues around the fan it arrived through, so each fan keeps
// its own loop; where the fan cannot be followed (non-manifold or inconsistently oriented faces)
// the unused outgoing boundary edge with the smallest index is taken. Loops are ordered by their
// first boundary edge in edge order and start at that edge; the result is deterministic.
std::vector<BoundaryLoop> boundary_loops(const Eigen::Ref<const MatX3d>& V,
                                         const Eigen::Ref<const MatX3i>& F,
                                         const Connectivity& topo);
std::vector<BoundaryLoop> boundary_loops(const Eigen::Ref<const MatX3d>& V,
                                         const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
