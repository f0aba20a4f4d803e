// Small mesh helpers shared by the deformation losses (unique edges, vertex rings). Kept local to
// the losses so they depend only on plain V/F inputs.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg::loss_detail {

// Unique undirected edges of F as #E by 2 (i < j), sorted lexicographically.
Eigen::Matrix<int, Eigen::Dynamic, 2> unique_edges(const Eigen::Ref<const MatX3i>& F);

// Throws InvalidInputError("<who>: ...") unless every index of F is in [0, num_vertices).
void check_faces(const Eigen::Ref<const MatX3i>& F, Eigen::Index num_vertices,
                 const std::string& who);

}  // namespace gg::loss_detail
