#include "gg/templates/mesh_panel.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Geometry>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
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

bool on_constraint(const CDT& cdt, VH v) {
  auto e = cdt.incident_edges(v), end = e;
  if (e == nullptr) return false;
  do {
    if (cdt.is_constrained(*e)) return true;
  } while (++e != end);
  return false;
}

}  // namespace

bool mesh_panel(const Panel& panel, const std::vector<std::vector<double>>& edge_u,
                const std::vector<char>& stitched, const PanelMeshOptions& options,
                PanelMesh& out, std::vector<std::vector<double>>& added) {
  const double h = options.particle_distance;
  const int ne = static_cast<int>(panel.edges.size());
  added.assign(ne, {});
  // Outline points in order.
  std::vector<Eigen::Vector2d> poly;
  std::vector<int> pe;
  std::vector<double> pu;
  for (int e = 0; e < ne; ++e)
    for (double u : edge_u[e]) {
      poly.push_back(edge_point(panel, e, u));
      pe.push_back(e);
      pu.push_back(u);
    }
  const int nb = static_cast<int>(poly.size());
  CDT cdt;
  std::vector<VH> handles(nb);
  std::map<VH, int> index;
  for (int i = 0; i < nb; ++i) {
    handles[i] = cdt.insert(Point(poly[i].x(), poly[i].y()));
    index[handles[i]] = i;
  }
  if (static_cast<int>(index.size()) != nb)
    throw InvalidInputError(fmt::format("panel '{}': two outline points coincide at particle distance {} cm",
                                        panel.name, h));
  for (int i = 0; i < nb; ++i) cdt.insert_constraint(handles[i], handles[(i + 1) % nb]);
  // Interior seeds on a triangular lattice at the particle distance, kept off the outline, so that
  // the refinement has little left to do near the outline (where it would split outline segments).
  {
    Eigen::AlignedBox2d box;
    for (const auto& p : poly) box.extend(p);
    const double dy = h * std::sqrt(3.0) / 2;
    int row = 0;
    for (double y = box.min().y() + 0.5 * dy; y < box.max().y(); y += dy, ++row) {
      for (double x = box.min().x() + (row % 2 ? 0.5 * h : 0.0); x < box.max().x(); x += h) {
        const Eigen::Vector2d p(x, y);
        bool inside = false;
        double dmin = 1e300;
        for (int i = 0, j = nb - 1; i < nb; j = i++) {
          const Eigen::Vector2d a = poly[j], b = poly[i];
          if ((a.y() > y) != (b.y() > y) && x < a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x())) inside = !inside;
          const double s = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
          dmin = std::min(dmin, (a + s * (b - a) - p).norm());
        }
        if (inside && dmin >= 0.7 * h) cdt.insert(Point(x, y));
      }
    }
  }
  const auto is_stitched_vertex = [&](VH v) {
    const auto it = index.find(v);
    if (it == index.end()) return false;
    const int i = it->second;
    // A corner belongs to the edge it starts and to the one that ends there.
    return stitched[pe[i]] || (pu[i] == 0.0 && stitched[(pe[i] + ne - 1) % ne]);
  };
  // The domain: the faces inside the outline (marked by the mesher, which refines nothing here:
  // refinement splits outline segments, and stitched edges must keep the vertices they share).
  Mesher mesher(cdt);
  mesher.mark_facets();
  for (int round = 0; round < 8; ++round) {
    // Interior edges between two stitched outline vertices get a Steiner point at their middle.
    std::vector<Point> split;
    for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end(); ++e) {
      if (cdt.is_constrained(*e)) continue;
      const auto f = e->first;
      const auto g = f->neighbor(e->second);
      if (!f->is_in_domain() || cdt.is_infinite(g) || !g->is_in_domain()) continue;
      const VH a = f->vertex(CDT::cw(e->second)), b = f->vertex(CDT::ccw(e->second));
      if (is_stitched_vertex(a) && is_stitched_vertex(b)) split.push_back(CGAL::midpoint(a->point(), b->point()));
    }
    if (split.empty()) break;
    for (const Point& p : split) cdt.insert(p);
    mesher.mark_facets();
  }
  // Steiner points the refinement put on the outline.
  bool complete = true;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    if (index.count(v)) continue;
    if (!on_constraint(cdt, v)) continue;
    const Eigen::Vector2d q(v->point().x(), v->point().y());
    int best = -1;
    double bd = 1e300, bs = 0;
    for (int i = 0; i < nb; ++i) {
      const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % nb];
      const double s = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      const double d = (a + s * (b - a) - q).norm();
      if (d < bd) bd = d, best = i, bs = s;
    }
    const int e = pe[best];
    const double u0 = pu[best];
    const double u1 = pe[(best + 1) % nb] == e && (best + 1) % nb != 0 ? pu[(best + 1) % nb] : 1.0;
    added[e].push_back(u0 + bs * (u1 - u0));
    complete = false;
  }
  if (!complete) return false;
  // Extract: outline vertices first, in outline order, then the interior ones.
  std::map<VH, int> id;
  for (int i = 0; i < nb; ++i) id[handles[i]] = i;
  std::vector<Eigen::Vector2d> pts = poly;
  std::vector<Eigen::Vector3i> tris;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      const VH v = f->vertex(k);
      auto it = id.find(v);
      if (it == id.end()) {
        it = id.emplace(v, static_cast<int>(pts.size())).first;
        pts.emplace_back(v->point().x(), v->point().y());
      }
      t[k] = it->second;
    }
    tris.push_back(t);
  }
  // Laplacian smoothing of the interior vertices; a pass that would flip a triangle is dropped.
  {
    std::vector<std::vector<int>> nbr(pts.size());
    for (const auto& t : tris)
      for (int k = 0; k < 3; ++k) nbr[t[k]].push_back(t[(k + 1) % 3]);
    const auto orient = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
      return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    };
    for (int it = 0; it < options.smoothing_iterations; ++it) {
      std::vector<Eigen::Vector2d> next = pts;
      for (std::size_t v = nb; v < pts.size(); ++v) {
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        for (int u : nbr[v]) sum += pts[u];
        if (!nbr[v].empty()) next[v] = sum / double(nbr[v].size());
      }
      bool ok = true;
      for (const auto& t : tris) ok = ok && orient(next[t[0]], next[t[1]], next[t[2]]) > 0;
      if (!ok) break;
      pts = std::move(next);
    }
  }
  out.P.resize(static_cast<Eigen::Index>(pts.size()), 2);
  for (std::size_t i = 0; i < pts.size(); ++i) out.P.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  out.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t i = 0; i < tris.size(); ++i) out.F.row(static_cast<Eigen::Index>(i)) = tris[i].transpose();
  out.outline_edge = pe;
  out.outline_u = pu;
  return true;
}

}  // namespace gg::templates
