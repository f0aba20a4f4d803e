#include "gg/templates/mesh_panel.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <Eigen/Geometry>
#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg::templates {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
using Mesher = CGAL::Delaunay_mesher_2<CDT, Criteria>;
using Point = K::Point_2;
using VH = CDT::Vertex_handle;
using P2 = Eigen::Vector2d;

struct Triangulation {
  std::vector<P2> pts;  // outline first
  std::vector<Eigen::Vector3i> tris;
};

// Constrained Delaunay triangulation of the outline `poly` (closed) with free points `inner`,
// restricted to the inside; then every interior edge joining two stitched outline vertices is
// split at its middle.
Triangulation triangulate(const std::string& panel, const std::vector<P2>& poly, const std::vector<char>& stitched_vertex,
                          const std::vector<P2>& inner) {
  const int nb = static_cast<int>(poly.size());
  CDT cdt;
  std::vector<VH> handles(nb);
  std::map<VH, int> index;
  for (int i = 0; i < nb; ++i) {
    handles[i] = cdt.insert(Point(poly[i].x(), poly[i].y()));
    index[handles[i]] = i;
  }
  if (static_cast<int>(index.size()) != nb)
    throw InvalidInputError(fmt::format("panel '{}': two outline points coincide", panel));
  for (int i = 0; i < nb; ++i) cdt.insert_constraint(handles[i], handles[(i + 1) % nb]);
  for (const P2& p : inner) cdt.insert(Point(p.x(), p.y()));
  // The mesher only marks the faces inside the outline here: its refinement would split outline
  // segments, and stitched edges must keep the vertices they share with their partners.
  Mesher mesher(cdt);
  mesher.mark_facets();
  const auto stitched = [&](VH v) {
    const auto it = index.find(v);
    return it != index.end() && stitched_vertex[it->second];
  };
  for (int round = 0; round < 8; ++round) {
    std::vector<Point> split;
    for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end(); ++e) {
      if (cdt.is_constrained(*e)) continue;
      const auto f = e->first;
      const auto g = f->neighbor(e->second);
      if (!f->is_in_domain() || cdt.is_infinite(g) || !g->is_in_domain()) continue;
      const VH a = f->vertex(CDT::cw(e->second)), b = f->vertex(CDT::ccw(e->second));
      if (stitched(a) && stitched(b)) split.push_back(CGAL::midpoint(a->point(), b->point()));
    }
    if (split.empty()) break;
    for (const Point& p : split) cdt.insert(p);
    mesher.mark_facets();
  }
  Triangulation t;
  t.pts = poly;
  std::map<VH, int> id;
  for (int i = 0; i < nb; ++i) id[handles[i]] = i;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      const VH v = f->vertex(k);
      auto it = id.find(v);
      if (it == id.end()) {
        it = id.emplace(v, static_cast<int>(t.pts.size())).first;
        t.pts.emplace_back(v->point().x(), v->point().y());
      }
      tri[k] = it->second;
    }
    t.tris.push_back(tri);
  }
  return t;
}

double orient(const P2& a, const P2& b, const P2& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

// Laplacian passes over the vertices after the outline; a pass that would flip a triangle is
// dropped.
void smooth(Triangulation& t, int nb, int passes) {
  std::vector<std::vector<int>> nbr(t.pts.size());
  for (const auto& tri : t.tris)
    for (int k = 0; k < 3; ++k) nbr[tri[k]].push_back(tri[(k + 1) % 3]);
  for (int it = 0; it < passes; ++it) {
    std::vector<P2> next = t.pts;
    for (std::size_t v = nb; v < t.pts.size(); ++v) {
      if (nbr[v].empty()) continue;
      P2 sum = P2::Zero();
      for (int u : nbr[v]) sum += t.pts[u];
      next[v] = sum / double(nbr[v].size());
    }
    bool ok = true;
    for (const auto& tri : t.tris) ok = ok && orient(next[tri[0]], next[tri[1]], next[tri[2]]) > 0;
    if (!ok) break;
    t.pts = std::move(next);
  }
}

}  // namespace

PanelMesh mesh_panel(const Panel& panel, const std::vector<std::vector<double>>& edge_u,
                     const std::vector<char>& stitched, const PanelMeshOptions& options) {
  const double h = options.particle_distance;
  const int ne = static_cast<int>(panel.edges.size());
  std::vector<P2> poly;
  PanelMesh out;
  for (int e = 0; e < ne; ++e)
    for (double u : edge_u[e]) {
      poly.push_back(edge_point(panel, e, u));
      out.outline_edge.push_back(e);
      out.outline_u.push_back(u);
    }
  const int nb = static_cast<int>(poly.size());
  std::vector<char> stitched_vertex(nb);
  for (int i = 0; i < nb; ++i) {
    const int e = out.outline_edge[i];
    // A corner belongs to the edge it starts and to the one that ends there.
    stitched_vertex[i] = stitched[e] || (out.outline_u[i] == 0.0 && stitched[(e + ne - 1) % ne]);
  }
  // Interior seeds on a triangular lattice at the particle distance, kept off the outline.
  std::vector<P2> inner;
  Eigen::AlignedBox2d box;
  for (const auto& p : poly) box.extend(p);
  const double dy = h * std::sqrt(3.0) / 2;
  int row = 0;
  for (double y = box.min().y() + 0.5 * dy; y < box.max().y(); y += dy, ++row) {
    for (double x = box.min().x() + (row % 2 ? 0.5 * h : 0.0); x < box.max().x(); x += h) {
      const P2 p(x, y);
      bool inside = false;
      double dmin = 1e300;
      for (int i = 0, j = nb - 1; i < nb; j = i++) {
        const P2 a = poly[j], b = poly[i];
        if ((a.y() > y) != (b.y() > y) && x < a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x())) inside = !inside;
        const double s = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        dmin = std::min(dmin, (a + s * (b - a) - p).norm());
      }
      if (inside && dmin >= 0.7 * h) inner.push_back(p);
    }
  }
  // Triangulate, smooth, and triangulate the smoothed points again (each Delaunay pass restores
  // the angles the smoothing traded away); the last triangulation is not smoothed.
  Triangulation t = triangulate(panel.name, poly, stitched_vertex, inner);
  for (int round = 0; round < options.rounds; ++round) {
    smooth(t, nb, options.smoothing_iterations);
    t = triangulate(panel.name, poly, stitched_vertex, std::vector<P2>(t.pts.begin() + nb, t.pts.end()));
  }
  out.P.resize(static_cast<Eigen::Index>(t.pts.size()), 2);
  for (std::size_t i = 0; i < t.pts.size(); ++i) out.P.row(static_cast<Eigen::Index>(i)) = t.pts[i].transpose();
  out.F.resize(static_cast<Eigen::Index>(t.tris.size()), 3);
  for (std::size_t i = 0; i < t.tris.size(); ++i) out.F.row(static_cast<Eigen::Index>(i)) = t.tris[i].transpose();
  return out;
}

}  // namespace gg::templates
