// Panel mesher: a constrained Delaunay triangulation of a panel's outline refined to a particle
// distance (interior seeds on a triangular lattice, CGAL's Delaunay_mesher_2 with exact predicates, then
// Laplacian smoothing of the interior),
// with the outline's vertices where the caller puts them, so that stitched edges can share them.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"
#include "gg/templates/pattern.h"

namespace gg::templates {

struct PanelMeshOptions {
  double particle_distance = 2.0;  // cm: target edge length
  int smoothing_iterations = 6;    // Laplacian passes over the interior vertices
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
// (each list starts with 0, ascending, below 1). The refinement may split outline segments; the
// fractions of such new points are appended to (*added)[e] and nothing is returned meshed until the
// caller has put them into edge_u (and into the stitched partner edges) and called again: the
// function returns false then. `stitched[e]`: no interior edge may join two vertices of stitched
// edges (after stitching it would be shared by four faces); such edges are split.
bool mesh_panel(const Panel& panel, const std::vector<std::vector<double>>& edge_u,
                const std::vector<char>& stitched, const PanelMeshOptions& options,
                PanelMesh& out, std::vector<std::vector<double>>& added);

}  // namespace gg::templates
