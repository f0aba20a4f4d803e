// Unique undirected edges of a triangle mesh with the faces around each edge. The building block
// of the topology analysis (boundary, non-manifold and orientation checks) and of per-edge
// quantities such as dihedral angles.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct EdgeTopology {
  Eigen::MatrixX2i E;  // #E by 2 edges, E(e,0) < E(e,1), sorted lexicographically
  // Face f's edge k joins corners k and (k+1)%3: FE(f,k) indexes E, or -1 when the two corners
  // are the same vertex (a degenerate face).
  MatX3i FE;
  // Faces around edge e are edge_faces[edge_face_start[e] .. edge_face_start[e+1]), in increasing
  // face order; edge_corners holds the matching corner k of that face.
  std::vector<int> edge_face_start;  // #E + 1
  std::vector<int> edge_faces;
  std::vector<int> edge_corners;

  int num_edges() const { return static_cast<int>(E.rows()); }
  int num_edge_faces(int e) const { return edge_face_start[e + 1] - edge_face_start[e]; }
  // True when face f (which contains edge e at corner k) runs along it from E(e,0) to E(e,1).
  bool runs_forward(const Eigen::Ref<const MatX3i>& F, int e, int f, int k) const {
    return F(f, k) == E(e, 0);
  }
};

// Builds the edge table of F (indices must be valid; O(F log F)).
EdgeTopology build_edge_topology(const Eigen::Ref<const MatX3i>& F);

}  // namespace gg
