// One-call topology report of a triangle mesh: boundary loops, non-manifold edges and vertices,
// orientation consistency, components, Euler characteristic and the defects that cleaning
// removes (duplicate / unreferenced vertices, degenerate faces). Run it on welded positions
// (weld.h) when the mesh is split at UV seams.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/connectivity.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

struct TopologyReport {
  int num_vertices = 0;             // #V, including unreferenced ones
  int num_referenced_vertices = 0;  // vertices used by at least one face
  int num_faces = 0;
  int num_edges = 0;
  Connectivity edges;

  std::vector<int> boundary_edges;      // edges with exactly one face
  std::vector<int> nonmanifold_edges;   // edges with more than two faces
  std::vector<int> inconsistent_edges;  // edges with two faces that run it the same way
  // Vertices whose incident faces form more than one fan (connected through edges at the vertex),
  // e.g. the centre of a bow tie.
  std::vector<int> nonmanifold_vertices;
  std::vector<BoundaryLoop> boundary_loops;
  Components components;
  // V - E + F with V counting referenced vertices only.
  int euler_characteristic = 0;

  std::vector<int> duplicate_vertices;     // vertices at exactly the position of a lower one
  std::vector<int> unreferenced_vertices;  // vertices no face uses
  // Faces with a repeated index or zero area (twice the area <= 1e-12 * longest edge squared).
  std::vector<int> degenerate_faces;

  bool is_edge_manifold() const { return nonmanifold_edges.empty(); }
  bool is_manifold() const { return nonmanifold_edges.empty() && nonmanifold_vertices.empty(); }
  bool is_consistently_oriented() const { return inconsistent_edges.empty(); }
};

// Faces with a repeated vertex index or (numerically) zero area, in increasing order.
std::vector<int> degenerate_faces(const Eigen::Ref<const MatX3d>& V,
                                  const Eigen::Ref<const MatX3i>& F);

// Vertices whose incident faces form more than one fan around them.
std::vector<int> nonmanifold_vertices(const Eigen::Ref<const MatX3i>& F, const Connectivity& topo,
                                      int num_vertices);

// Analyses (V, F). Throws InvalidInputError if F references a vertex outside V.
TopologyReport analyze_topology(const Eigen::Ref<const MatX3d>& V,
                                const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
