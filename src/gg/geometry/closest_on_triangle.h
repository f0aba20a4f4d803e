// The point of a triangle nearest a query point (Ericson, Real-Time Collision Detection 5.1.5),
// with the feature it lies on: for distance fields, closest-point maps between meshes.
#pragma once

#include <Eigen/Core>

namespace gg {

// region: 0 face interior, 1..3 vertex a, b, c, 4..6 edge ab, bc, ca.
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c, int& region);

}  // namespace gg
