// A coarser copy of a triangle mesh with well-shaped triangles: CGAL's isotropic remeshing at the
// edge length of equilateral triangles of the requested count; boundary edges are split and
// collapsed but never smoothed, so the openings keep their outline. For the deformation's first
// stage on a fine template (DeformConfig::coarse_mesh_faces); edge-collapse decimation was tried
// there and leaves slivers whose stretch across no edge goes unpenalised (docs/PERFORMANCE.md).
#pragma once

#include <optional>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg {

// Inputs:  V  #V by 3 positions
//          F  #F by 3 triangles indexing V, consistently oriented
//          target_faces  about this many faces in the result (> 0, else InvalidInputError)
// Returns  the remeshed surface (V and F only, unreferenced vertices dropped) with roughly
//          target_faces faces, its vertices on the input surface, or std::nullopt when the input
//          is not an oriented 2-manifold (a non-manifold edge or vertex, inconsistent orientation,
//          a face with a repeated vertex). A mesh with no more than target_faces faces comes back
//          with the same faces, unreferenced vertices dropped.
std::optional<TriMesh> coarsen(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F, int target_faces);

}  // namespace gg
