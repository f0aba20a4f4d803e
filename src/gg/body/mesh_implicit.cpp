#include "gg/body/mesh_implicit.h"

#include <map>

#include <Eigen/Geometry>

#include <CGAL/Complex_2_in_triangulation_3.h>
#include <CGAL/IO/facets_in_complex_2_to_triangle_mesh.h>
#include <CGAL/Implicit_surface_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_default_criteria_3.h>
#include <CGAL/Surface_mesh_default_triangulation_3.h>
#include <CGAL/make_surface_mesh.h>
#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg::body {
namespace {

using Tr = CGAL::Surface_mesh_default_triangulation_3;
using C2t3 = CGAL::Complex_2_in_triangulation_3<Tr>;
using GT = Tr::Geom_traits;
using Point3 = GT::Point_3;
using FT = GT::FT;

struct Fn {
  const std::function<double(const Eigen::Vector3d&)>* f;
  FT operator()(const Point3& p) const { return (*f)(Eigen::Vector3d(p.x(), p.y(), p.z())); }
};

// Moves p onto the zero set along the gradient (a few Newton steps, central differences).
Eigen::Vector3d project(const std::function<double(const Eigen::Vector3d&)>& f, Eigen::Vector3d p) {
  const double h = 1e-5;
  for (int it = 0; it < 8; ++it) {
    const double v = f(p);
    Eigen::Vector3d g;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[k] = h;
      g[k] = (f(p + e) - f(p - e)) / (2 * h);
    }
    const double gg = g.squaredNorm();
    if (gg < 1e-20) break;
    p -= v * g / gg;
    if (std::abs(v) < 1e-9) break;
  }
  return p;
}

}  // namespace

TriMesh mesh_implicit_surface(const std::function<double(const Eigen::Vector3d&)>& f,
                              const ImplicitMeshOptions& o) {
  if (!(f(o.centre) < 0)) throw InvalidInputError("implicit surface: the centre is not inside");
  Tr tr;
  C2t3 c2t3(tr);
  for (const auto& s : o.seeds) {
    const Eigen::Vector3d p = project(f, s);
    if ((p - o.centre).norm() < o.bounding_radius) tr.insert(Point3(p.x(), p.y(), p.z()));
  }
  using Surface = CGAL::Implicit_surface_3<GT, Fn>;
  const Surface surface(Fn{&f}, GT::Sphere_3(Point3(o.centre.x(), o.centre.y(), o.centre.z()),
                                            o.bounding_radius * o.bounding_radius),
                        1e-6);
  const CGAL::Surface_mesh_default_criteria_3<Tr> criteria(o.angle_bound_deg, o.radius_bound,
                                                           o.distance_bound);
  // No random initial points (CGAL seeds its default generator from the clock): the seeds above
  // start the refinement, so the mesh is the same on every run.
  CGAL::make_surface_mesh(c2t3, surface, criteria, CGAL::Manifold_tag(), 0);

  CGAL::Surface_mesh<Point3> sm;
  CGAL::facets_in_complex_2_to_triangle_mesh(c2t3, sm);
  TriMesh m;
  m.V.resize(static_cast<Eigen::Index>(sm.number_of_vertices()), 3);
  std::map<std::size_t, int> index;
  int n = 0;
  for (auto v : sm.vertices()) {
    const Point3& p = sm.point(v);
    m.V.row(n) << p.x(), p.y(), p.z();
    index[static_cast<std::size_t>(v)] = n++;
  }
  m.F.resize(static_cast<Eigen::Index>(sm.number_of_faces()), 3);
  int fi = 0;
  for (auto face : sm.faces()) {
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(face), sm)) {
      if (k < 3) m.F(fi, k) = index[static_cast<std::size_t>(v)];
      ++k;
    }
    if (k != 3) throw SolverError("implicit surface: mesher returned a non-triangle face");
    ++fi;
  }
  if (m.F.rows() == 0) throw SolverError("implicit surface: the mesher found no surface");
  // Orientation: outward when the signed volume is positive.
  double vol = 0;
  for (int i = 0; i < m.F.rows(); ++i) {
    const Eigen::Vector3d a = m.V.row(m.F(i, 0)), b = m.V.row(m.F(i, 1)), c = m.V.row(m.F(i, 2));
    vol += a.dot(b.cross(c)) / 6.0;
  }
  if (vol < 0) m.F.col(1).swap(m.F.col(2));
  return m;
}

}  // namespace gg::body
