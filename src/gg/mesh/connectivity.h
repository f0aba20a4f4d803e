// The one connectivity object of a triangle mesh, built once from its faces: unique edges with the
// faces around each, each face's edges, the neighbouring face and opposite vertex across every
// edge, and the connected components under both meanings of "connected". Topology is fixed while
// positions move (in an optimiser, a renderer, a simulator), so every consumer — topology
// analysis, losses, the rasterizer's antialiasing, the Poisson solver's pins — builds this once
// per mesh and shares it; positions never enter it.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Connected components of the faces. Components are numbered by their lowest face index.
struct Components {
  int count = 0;
  Eigen::VectorXi face_component;    // #F component id per face
  // #V component id per vertex: the lowest id among its faces, -1 for unreferenced vertices.
  Eigen::VectorXi vertex_component;
};

struct Connectivity {
  int num_vertices = 0;  // #V (vertices no face references included)
  Eigen::MatrixX2i E;    // #E by 2 edges, E(e,0) < E(e,1), sorted lexicographically
  // Face f's edge k joins corners k and (k+1)%3: FE(f,k) indexes E, or -1 when the two corners
  // are the same vertex (a degenerate face).
  MatX3i FE;
  // Faces around edge e are edge_faces[edge_face_start[e] .. edge_face_start[e+1]), in increasing
  // face order; edge_corners holds the matching corner k of that face.
  std::vector<int> edge_face_start;  // #E + 1
  std::vector<int> edge_faces;
  std::vector<int> edge_corners;
  // Edge neighbours of vertex v: neighbors[neighbor_start[v] .. neighbor_start[v+1]), in edge
  // order (#V + 1 starts).
  std::vector<int> neighbor_start;
  std::vector<int> neighbors;
  // #F by 3: across edge k of face f (manifold edges, exactly two faces), the other face and its
  // vertex that is not on the edge; -1 on boundary, non-manifold and degenerate edges.
  MatX3i adjacent;
  MatX3i opposite;
  // Faces connected through shared EDGES: the pieces of a garment as a tailor sees them (two
  // panels touching at one vertex are two pieces). What topology reports count.
  Components edge_components;
  // Faces connected through shared VERTICES: what a Laplacian couples, so the Poisson solve needs
  // one pinned vertex per component of this kind. Every vertex belongs to exactly one.
  Components vertex_components;

  int num_edges() const { return static_cast<int>(E.rows()); }
  int num_faces() const { return static_cast<int>(FE.rows()); }
  int num_edge_faces(int e) const { return edge_face_start[e + 1] - edge_face_start[e]; }
  // True when face f (which contains edge e at corner k) runs along it from E(e,0) to E(e,1).
  bool runs_forward(const Eigen::Ref<const MatX3i>& F, int e, int f, int k) const {
    return F(f, k) == E(e, 0);
  }
};

// Builds the connectivity of F. num_vertices: #V, or -1 for 1 + the largest index in F. Throws
// InvalidInputError when an index is negative or not below num_vertices. O(F log F).
Connectivity build_connectivity(const Eigen::Ref<const MatX3i>& F, int num_vertices = -1);

}  // namespace gg
