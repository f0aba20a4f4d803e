// Cleaning a mesh before it is factored or optimised: merge duplicate vertices, drop degenerate
// faces and unreferenced vertices. The maps let callers carry results back to the original layout.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

struct CleanOptions {
  bool merge_duplicates = true;
  // Vertices closer than merge_tol * bbox diagonal are merged (0 = identical positions only).
  double merge_tol = 0.0;
  bool remove_degenerate = true;  // repeated index (also after merging) or zero area
  bool remove_unreferenced = true;
};

struct CleanResult {
  TriMesh mesh;
  Eigen::VectorXi vertex_map;  // #V_old: old vertex -> new vertex, -1 if removed
  Eigen::VectorXi kept_faces;  // #F_new: new face -> old face
  int merged_vertices = 0;
  int removed_degenerate_faces = 0;
  int removed_unreferenced_vertices = 0;
  // Human-readable list of what was done, e.g. "merged 12 duplicate vertices"; empty if nothing.
  std::vector<std::string> actions;
};

// Cleans `mesh` (which must pass validate()). UVs, normals and their index buffers, face groups
// and materials follow the kept faces; UV and normal arrays themselves are left as they are.
// Vertex order is preserved (new indices ascend with the old ones).
CleanResult clean_mesh(const TriMesh& mesh, const CleanOptions& options = {});

}  // namespace gg
