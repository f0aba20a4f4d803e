// Panel mesher: CGAL's constrained Delaunay triangulation (exact predicates) of a panel's outline
// and interior points on a triangular lattice at the particle distance, smoothed and re-triangulated,
// with the outline's vertices where the caller puts them, so that stitched edges can share them.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"
#include "gg/templates/pattern.h"

namespace gg::templates {

struct PanelMeshOptions {
  double particle_distance = 2.0;  // cm: target edge length
  int smoothing_iterations = 3;    // Laplacian passes over the interior vertices per round
  int rounds = 3;                  // smoothing + re-triangulation rounds
};

struct PanelMesh {
  Eigen::MatrixX2d P;  // #P by 2 vertex positions (cm); the outline's vertices come first
  MatX3i F;            // #F by 3 triangles, counter-clockwise
  // Outline vertex i (i < #outline) lies on edge outline_edge[i] at arc-length fraction
  // outline_u[i] (corners: the edge that starts there, u = 0).
  std::vector<int> outline_edge;
  std::vector<double> outline_u;
  int num_outline() const { return static_cast<int>(outline_edge.size()); }
};

// Meshes `panel` with its outline vertices at the arc-length fractions edge_u[e] of each edge e
// (each list starts with 0, ascending, below 1); the outline is kept exactly, so stitched edges
// meshed with the same fractions share their vertices. `stitched[e]`: no interior edge may join
// two vertices of stitched edges (after stitching it would be shared by four faces); such edges
// are split. Throws InvalidInputError when two outline points coincide.
PanelMesh mesh_panel(const Panel& panel, const std::vector<std::vector<double>>& edge_u,
                     const std::vector<char>& stitched, const PanelMeshOptions& options);

}  // namespace gg::templates
