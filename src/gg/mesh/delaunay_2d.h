// Delaunay triangulation of 2D points (Bowyer-Watson with a visibility walk), what the panel
// mesher fills a sewing panel with; and the orientation predicate it is built on.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace gg {

// Twice the signed area of triangle (a, b, c): > 0 counter-clockwise, < 0 clockwise, 0 collinear.
double orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

// Triangles (indices into points, counter-clockwise) of the Delaunay triangulation of `points`,
// inserted in the given order; their union is the convex hull. Points must be distinct and
// finite (TopologyError when the point location fails).
std::vector<Eigen::Vector3i> delaunay_triangulation(const std::vector<Eigen::Vector2d>& points);

}  // namespace gg
