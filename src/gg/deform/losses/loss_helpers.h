// Input checks shared by the deformation losses (their edges come from gg::Connectivity).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg::loss_detail {

// Throws InvalidInputError("<who>: ...") unless every index of F is in [0, num_vertices).
void check_faces(const Eigen::Ref<const MatX3i>& F, Eigen::Index num_vertices,
                 const std::string& who);

}  // namespace gg::loss_detail
