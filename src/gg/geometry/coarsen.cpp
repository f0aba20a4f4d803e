#include "gg/geometry/coarsen.h"

#include <cmath>
#include <vector>

#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include "gg/core/errors.h"
#include "gg/mesh/topology.h"

namespace gg {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

}  // namespace

std::optional<TriMesh> coarsen(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F, int target_faces) {
  if (target_faces < 1) throw InvalidInputError("coarsen: target_faces must be positive");
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    if (F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2)) return std::nullopt;
  const TopologyReport topo = analyze_topology(V, F);
  if (!topo.is_manifold() || !topo.is_consistently_oriented()) return std::nullopt;

  Mesh mesh;
  std::vector<Mesh::Vertex_index> vid(std::size_t(V.rows()));
  for (Eigen::Index v = 0; v < V.rows(); ++v) vid[std::size_t(v)] = mesh.add_vertex(Point(V(v, 0), V(v, 1), V(v, 2)));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (mesh.add_face(vid[std::size_t(F(f, 0))], vid[std::size_t(F(f, 1))], vid[std::size_t(F(f, 2))]) ==
        Mesh::null_face())
      return std::nullopt;
  }
  for (Mesh::Vertex_index v : mesh.vertices())
    if (mesh.is_isolated(v)) mesh.remove_vertex(v);
  mesh.collect_garbage();
  if (Eigen::Index(mesh.number_of_faces()) > target_faces) {
    // Equilateral triangles of the mean area per target face: edge sqrt(4 A / (sqrt(3) n)).
    const double area = PMP::area(mesh);
    const double edge = std::sqrt(4.0 * area / (std::sqrt(3.0) * double(target_faces)));
    PMP::isotropic_remeshing(faces(mesh), edge, mesh, CGAL::parameters::number_of_iterations(3));
    mesh.collect_garbage();
  }

  TriMesh out;
  out.V.resize(Eigen::Index(mesh.number_of_vertices()), 3);
  std::vector<int> index(mesh.num_vertices(), -1);
  int n = 0;
  for (Mesh::Vertex_index v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    out.V.row(n) << p.x(), p.y(), p.z();
    index[v.idx()] = n++;
  }
  out.F.resize(Eigen::Index(mesh.number_of_faces()), 3);
  int f = 0;
  for (Mesh::Face_index face : mesh.faces()) {
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(face), mesh)) out.F(f, k++) = index[v.idx()];
    ++f;
  }
  return out;
}

}  // namespace gg
