#include "gg/mesh/relax_slivers.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/mesh/connectivity.h"
#include "gg/mesh/quality.h"

namespace gg {
namespace {

Eigen::RowVector3d face_normal(const MatX3d& V, const Eigen::Ref<const MatX3i>& F, int f) {
  return (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0)));
}

// The search around a vertex: kDirections in its tangent plane, at these fractions of its mean
// edge length (times the options' step).
constexpr int kDirections = 16;
constexpr double kSteps[] = {0.03, 0.07, 0.15, 0.3, 0.5};

}  // namespace

SliverRelaxResult relax_slivers(MatX3d& V, const Eigen::Ref<const MatX3i>& F, const SliverRelaxOptions& o) {
  if (!(o.min_angle_deg > 0.0 && o.min_angle_deg < 60.0) || o.rounds < 0 || !(o.step > 0.0 && o.step <= 1.0) ||
      !(o.keep_above_deg >= o.min_angle_deg && o.keep_above_deg <= 60.0) ||
      !(o.max_turn_deg > 0.0 && o.max_turn_deg < 90.0))
    throw InvalidInputError("relax_slivers: need 0 < min_angle_deg < 60, rounds >= 0, 0 < step <= 1, min_angle_deg <= keep_above_deg <= 60, 0 < max_turn_deg < 90");
  const int nv = int(V.rows());
  const Connectivity c = build_connectivity(F, nv);
  // Boundary vertices slide along their boundary (the chord between their two boundary
  // neighbours); others move in their tangent plane. Vertices on non-manifold edges, corners of
  // several boundaries and unreferenced ones stay.
  std::vector<std::vector<int>> boundary_nbrs(static_cast<std::size_t>(nv));
  std::vector<char> fixed(std::size_t(nv), 0);
  for (int e = 0; e < c.num_edges(); ++e) {
    const int a = c.E(e, 0), b = c.E(e, 1);
    if (c.num_edge_faces(e) == 1) {
      boundary_nbrs[std::size_t(a)].push_back(b);
      boundary_nbrs[std::size_t(b)].push_back(a);
    } else if (c.num_edge_faces(e) != 2) {
      fixed[std::size_t(a)] = fixed[std::size_t(b)] = 1;
    }
  }
  for (int v = 0; v < nv; ++v) {
    const std::size_t n = boundary_nbrs[std::size_t(v)].size();
    if (n != 0 && n != 2) fixed[std::size_t(v)] = 1;
  }
  std::vector<std::vector<int>> faces_of(static_cast<std::size_t>(nv));
  for (int f = 0; f < int(F.rows()); ++f)
    for (int k = 0; k < 3; ++k) faces_of[std::size_t(F(f, k))].push_back(f);

  Eigen::VectorXd angle = triangle_min_angles(V, F);
  SliverRelaxResult r;
  r.threshold_deg = o.min_angle_deg;
  r.min_angle_before = angle.size() ? angle.minCoeff() : 0.0;
  r.faces_below_before = int((angle.array() < o.min_angle_deg).count());
  const double cos_turn = std::cos(o.max_turn_deg * std::numbers::pi / 180.0);
  std::vector<char> moved(std::size_t(nv), 0);
  std::vector<Eigen::RowVector3d> normals, directions;
  // Three stages: first well-shaped neighbours are protected (down to keep_above_deg); then, for
  // the triangles still below the bound, they may give way down to the bound itself; last, any
  // move that raises the smallest angle around the vertex will do.
  for (int round = 0; round < 3 * o.rounds; ++round) {
    const int stage = round / o.rounds;
    const double keep = stage == 0 ? o.keep_above_deg : stage == 1 ? o.min_angle_deg : 0.0;
    std::vector<int> candidates;
    for (int f = 0; f < int(F.rows()); ++f)
      if (angle(f) < o.min_angle_deg)
        for (int k = 0; k < 3; ++k)
          if (!fixed[std::size_t(F(f, k))]) candidates.push_back(F(f, k));
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    bool any = false;
    for (int v : candidates) {
      const auto& around = faces_of[std::size_t(v)];
      if (around.empty()) continue;
      double before = 180.0, edge = 0.0;
      normals.clear();
      Eigen::RowVector3d vertex_normal = Eigen::RowVector3d::Zero();  // area-weighted
      for (int f : around) {
        before = std::min(before, angle(f));
        const Eigen::RowVector3d n = face_normal(V, F, f);
        vertex_normal += n;
        normals.push_back(n.normalized());
        for (int k = 0; k < 3; ++k) edge += (V.row(F(f, k)) - V.row(v)).norm() / double(2 * around.size());
      }
      // Candidate directions: along the boundary, or a fan in the tangent plane (so the surface,
      // and its outline where a crease's normal points outward, does not move).
      directions.clear();
      const auto& bn = boundary_nbrs[std::size_t(v)];
      if (bn.size() == 2) {
        const Eigen::RowVector3d t = V.row(bn[1]) - V.row(bn[0]);
        if (!(t.norm() > 0.0)) continue;
        directions = {t.normalized(), -t.normalized()};
      } else {
        if (!(vertex_normal.norm() > 0.0)) continue;
        const Eigen::RowVector3d n = vertex_normal.normalized();
        Eigen::RowVector3d u = n.cross(std::abs(n.x()) < 0.9 ? Eigen::RowVector3d::UnitX() : Eigen::RowVector3d::UnitY());
        u.normalize();
        const Eigen::RowVector3d w = n.cross(u);
        for (int k = 0; k < kDirections; ++k) {
          const double a = 2.0 * std::numbers::pi * k / kDirections;
          directions.push_back(std::cos(a) * u + std::sin(a) * w);
        }
      }
      const Eigen::RowVector3d start = V.row(v);
      double best = before;
      Eigen::RowVector3d best_pos = start;
      for (const Eigen::RowVector3d& d : directions)
        for (const double step : kSteps) {
          V.row(v) = start + o.step * step * edge * d;
          double after = 180.0;
          bool refused = false;
          for (std::size_t i = 0; i < around.size() && !refused; ++i) {
            const Eigen::RowVector3d n = face_normal(V, F, around[i]);
            const double len = n.norm();
            const double a = triangle_min_angle(V, F, around[i]);
            // No turned triangle, and none that was well shaped made worse than keep_above_deg.
            refused = !(len > 0.0) || n.dot(normals[i]) < cos_turn * len ||
                      a < std::min(angle(around[i]), keep);
            after = std::min(after, a);
          }
          if (!refused && after > best) {
            best = after;
            best_pos = V.row(v);
          }
        }
      V.row(v) = best_pos;
      if (best <= before) continue;
      for (int f : around) angle(f) = triangle_min_angle(V, F, f);
      moved[std::size_t(v)] = 1;
      any = true;
    }
    if (!any) round = (stage + 1) * o.rounds - 1;  // on to the next stage
  }
  r.moved_vertices = int(std::count(moved.begin(), moved.end(), 1));
  r.min_angle_after = angle.size() ? angle.minCoeff() : 0.0;
  r.faces_below_after = int((angle.array() < o.min_angle_deg).count());
  return r;
}

}  // namespace gg
