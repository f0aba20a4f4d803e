// Tape measurements of a body: the convex hull perimeter of the horizontal section through the
// torso at a given height, on a mesh or on an implicit surface.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg::body {

// Perimeter of the convex hull of 2D points (0 for fewer than 2 points).
double convex_hull_perimeter(std::vector<Eigen::Vector2d> points);

// Girth of the mesh at height y: the closed section loop (plane y = const) that encloses the
// point `centre` (x, z), measured as its convex hull perimeter. 0 when no loop encloses it.
double mesh_girth(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F, double y,
                  const Eigen::Vector2d& centre);

// The same on an implicit surface (negative inside): the first surface crossing of 360 rays from
// `centre` in the plane, measured the same way.
double implicit_girth(const std::function<double(const Eigen::Vector3d&)>& f, double y,
                      const Eigen::Vector2d& centre);

}  // namespace gg::body
