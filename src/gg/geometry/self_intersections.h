// Self-intersection test of a triangle mesh: pairs of faces that cross or touch each other away
// from the vertices they share. Run it on welded positions (weld.h), otherwise faces on either
// side of a UV seam touch along the seam and are reported.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// True if the closed triangles (p0,p1,p2) and (q0,q1,q2) have a common point (Moller's interval
// test, with the coplanar case handled in 2D). Distances below 1e-12 of the triangles' size count
// as zero, so touching triangles intersect.
bool triangles_intersect(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                         const Eigen::Vector3d& p2, const Eigen::Vector3d& q0,
                         const Eigen::Vector3d& q1, const Eigen::Vector3d& q2);

// Triangles (s,a1,a2) and (s,b1,b2) that share the vertex s: true if they have a common point
// other than s. Their intersection is a convex set on the line where their planes meet, which
// passes through s, so it is more than s exactly when both triangles leave s in the same
// direction along that line (in the coplanar case: when their corner wedges at s overlap).
bool triangles_intersect_sharing_vertex(const Eigen::Vector3d& s, const Eigen::Vector3d& a1,
                                        const Eigen::Vector3d& a2, const Eigen::Vector3d& b1,
                                        const Eigen::Vector3d& b2);

// All intersecting face pairs (i, j), i < j, sorted. Pairs sharing one vertex index are tested
// with triangles_intersect_sharing_vertex; pairs sharing an edge (two or three indices) are
// skipped: they meet along the edge by construction, and an overlap across it is a fold that
// analyze_quality reports as a folded edge. Degenerate (zero-area) faces are skipped as well
// (analyze_topology lists them). Parallel over faces; the result does not depend on the thread
// count.
std::vector<std::pair<int, int>> self_intersecting_pairs(const Eigen::Ref<const MatX3d>& V,
                                                         const Eigen::Ref<const MatX3i>& F);

// Number of pairs self_intersecting_pairs returns.
int count_self_intersections(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
