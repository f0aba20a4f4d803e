// Meshes the zero level set of an implicit function (negative inside) into a closed, manifold
// triangle mesh with guaranteed well-shaped triangles: CGAL's surface Delaunay refinement
// (Boissonnat-Oudot), whose angle bound of up to 30 degrees holds for every output triangle.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "gg/mesh/tri_mesh.h"

namespace gg::body {

struct ImplicitMeshOptions {
  double angle_bound_deg = 30.0;  // smallest angle of every output triangle (<= 30 terminates)
  double radius_bound = 0.01;     // largest surface Delaunay ball radius (about the edge length / sqrt 3)
  double distance_bound = 0.002;  // largest distance from a ball centre to its triangle's circumcentre
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // a point inside (f < 0)
  double bounding_radius = 1.0;   // the surface lies inside this sphere around `centre`
  // Points on or near the surface inserted before refinement, so that thin parts far from the
  // centre are found (they are projected onto the surface along the gradient first).
  std::vector<Eigen::Vector3d> seeds;
};

// f: R^3 -> R, negative inside, positive outside, continuous. Returns V (#V by 3) and F (#F by 3)
// oriented outward (counter-clockwise seen from outside). Throws SolverError when the result is
// empty or not closed.
TriMesh mesh_implicit_surface(const std::function<double(const Eigen::Vector3d&)>& f,
                              const ImplicitMeshOptions& options);

}  // namespace gg::body
