#include "gg/templates/relax_garment.h"

#include <algorithm>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/geometry/self_intersections.h"
#include "gg/mesh/connectivity.h"
#include "gg/sim/cloth.h"
#include "gg/sim/drape.h"

namespace gg::templates {

Eigen::VectorXd pattern_rest_lengths(const TriMesh& m, const Eigen::MatrixX2i& edges, double uv_scale) {
  if (!m.has_uvs() || !(uv_scale > 0)) throw InvalidInputError("pattern rest lengths: the mesh has no pattern UVs");
  std::map<std::pair<int, int>, std::pair<double, int>> sum;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      const double l = (m.UV.row(m.FUV(f, k)) - m.UV.row(m.FUV(f, (k + 1) % 3))).norm() / uv_scale / 100.0;
      auto& s = sum[{std::min(a, b), std::max(a, b)}];
      s.first += l;
      s.second += 1;
    }
  Eigen::VectorXd out(edges.rows());
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const auto it = sum.find({std::min(edges(e, 0), edges(e, 1)), std::max(edges(e, 0), edges(e, 1))});
    if (it == sum.end()) throw InvalidInputError("pattern rest lengths: an edge is on no face");
    out(e) = it->second.first / it->second.second;
  }
  return out;
}

double pattern_strain(const TriMesh& m, double uv_scale) {
  std::map<std::pair<int, int>, char> seen;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      seen[{std::min(a, b), std::max(a, b)}] = 1;
    }
  Eigen::MatrixX2i E(static_cast<Eigen::Index>(seen.size()), 2);
  Eigen::Index e = 0;
  for (const auto& [k, v] : seen) E.row(e++) << k.first, k.second;
  const Eigen::VectorXd l0 = pattern_rest_lengths(m, E, uv_scale);
  double s = 0;
  for (e = 0; e < E.rows(); ++e) s += std::abs((m.V.row(E(e, 0)) - m.V.row(E(e, 1))).norm() - l0(e)) / l0(e);
  return E.rows() > 0 ? s / double(E.rows()) : 0.0;
}

MatX3d relax_garment(const TriMesh& m, double uv_scale, const RelaxOptions& o) {
  if (o.frames <= 0) return m.V;
  sim::ClothParams p;
  p.gravity.setZero();
  p.air_damping = o.air_damping;
  p.self_collision = true;
  p.bend_compliance = o.bend_compliance;
  p.substeps = o.substeps;
  // The body's friction (ClothParams' default) holds the cloth where the growing proxy pushes it:
  // without it a waistband creeps along the tapering hips and trousers slip off.
  sim::ClothSolver solver(m.V, m.F, p);
  const Eigen::VectorXd rest_lengths = pattern_rest_lengths(m, solver.edges(), uv_scale);
  solver.set_rest_lengths(rest_lengths);
  double inset0 = 0;
  if (o.body) {
    // The grid covers the garment and a body's depth (the garment only grows to it).
    Eigen::Vector3d lo = m.V.colwise().minCoeff().transpose() - Eigen::Vector3d::Constant(0.06);
    Eigen::Vector3d hi = m.V.colwise().maxCoeff().transpose() + Eigen::Vector3d::Constant(0.06);
    lo.z() = std::min(lo.z(), -0.24);
    hi.z() = std::max(hi.z(), 0.24);
    solver.set_body_sdf(body_proxy_sdf(*o.body, lo, hi, o.sdf_cell));
    inset0 = sim::dressing_inset(solver, m.V, o.max_inset);
    solver.set_body_inset(inset0);
  }
  // Self-collision keeps vertices apart, not triangles, and a body pushing from inside can crease
  // the cloth where it is tight: a state is kept only when it has no more self-intersections and
  // no more folded edges (adjacent faces at more than 90 degrees) than the input. Folds on a
  // panel only a few triangles wide (a band collar, whose ends the relaxation creases as a sewn
  // collar's are) are not counted.
  const bool grouped = m.face_group.size() == m.num_faces() && !m.group_names.empty();
  std::vector<char> narrow(std::max<std::size_t>(1, m.group_names.size()), 0);
  if (grouped) {
    std::vector<double> sorted(rest_lengths.data(), rest_lengths.data() + rest_lengths.size());
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median = sorted[sorted.size() / 2];
    // A panel's width in the pattern (UV) layout: twice its area over its outline's length (a
    // band's height, half a square's side). A bounding box would call a band collar that follows
    // a deep neckline wide, count its end creases as folds and reject every relaxed state.
    const std::size_t ng = m.group_names.size();
    std::vector<double> area(ng, 0), outline(ng, 0);
    for (int f = 0; f < m.num_faces(); ++f) {
      const Eigen::Vector2d a = m.UV.row(m.FUV(f, 0)), b = m.UV.row(m.FUV(f, 1)), c = m.UV.row(m.FUV(f, 2));
      area[m.face_group(f)] += 0.5 * std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    }
    const Connectivity uv = build_connectivity(m.FUV, int(m.UV.rows()));
    for (int e = 0; e < uv.num_edges(); ++e)  // one face on a UV edge: the panel's outline
      if (uv.num_edge_faces(e) == 1)
        outline[m.face_group(uv.edge_faces[uv.edge_face_start[e]])] += (m.UV.row(uv.E(e, 0)) - m.UV.row(uv.E(e, 1))).norm();
    for (std::size_t g = 0; g < ng; ++g)
      narrow[g] = outline[g] > 0 && 2 * area[g] / outline[g] / uv_scale / 100.0 < 4 * median;
  }
  // Face pairs of the interior edges (the first face on an edge with each other one), not on
  // narrow panels.
  std::vector<std::pair<int, int>> hinges;
  {
    const auto on_narrow = [&](int face) { return grouped && narrow[m.face_group(face)]; };
    const Connectivity c = build_connectivity(m.F, int(m.V.rows()));
    for (int e = 0; e < c.num_edges(); ++e) {
      const int first = c.edge_faces[c.edge_face_start[e]];
      for (int k = c.edge_face_start[e] + 1; k < c.edge_face_start[e + 1]; ++k)
        if (!on_narrow(first) && !on_narrow(c.edge_faces[k])) hinges.emplace_back(first, c.edge_faces[k]);
    }
  }
  const auto folds = [&](const MatX3d& X) {
    const auto normal = [&](int f) {
      return (X.row(m.F(f, 1)) - X.row(m.F(f, 0))).cross(X.row(m.F(f, 2)) - X.row(m.F(f, 0))).eval();
    };
    int n = 0;
    for (const auto& [f, g] : hinges) n += normal(f).dot(normal(g)) < 0;
    return n;
  };
  const int allowed = count_self_intersections(m.V, m.F), allowed_folds = folds(m.V);
  MatX3d best = m.V;
  const int grow = std::max(1, std::min(o.grow_frames, o.frames));
  for (int f = 1; f <= o.frames; ++f) {
    if (o.body) solver.set_body_inset_target(inset0 * std::max(0.0, 1.0 - double(f) / grow));
    solver.step(1.0 / 24);
    if (f % 4 != 0 && f != o.frames) continue;
    if (folds(solver.positions()) <= allowed_folds && count_self_intersections(solver.positions(), m.F) <= allowed)
      best = solver.positions();
  }
  return best;
}

}  // namespace gg::templates
