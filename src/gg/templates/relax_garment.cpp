#include "gg/templates/relax_garment.h"

#include <map>
#include <utility>

#include "gg/core/errors.h"
#include "gg/geometry/self_intersections.h"
#include "gg/sim/cloth.h"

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
  sim::ClothSolver solver(m.V, m.F, p);
  solver.set_rest_lengths(pattern_rest_lengths(m, solver.edges(), uv_scale));
  // Self-collision keeps vertices apart, not triangles: a state is kept only when it has no more
  // self-intersections than the input.
  const int allowed = count_self_intersections(m.V, m.F);
  MatX3d best = m.V;
  for (int f = 1; f <= o.frames; ++f) {
    solver.step(1.0 / 24);
    if ((f % 4 == 0 || f == o.frames) && count_self_intersections(solver.positions(), m.F) <= allowed)
      best = solver.positions();
  }
  return best;
}

}  // namespace gg::templates
