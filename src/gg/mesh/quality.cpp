#include "gg/mesh/quality.h"

#include <algorithm>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "gg/mesh/connectivity.h"

namespace gg {

StatSummary summarize(const Eigen::Ref<const Eigen::VectorXd>& x) {
  StatSummary s;
  const Eigen::Index n = x.size();
  if (n == 0) return s;
  std::vector<double> v(x.data(), x.data() + n);
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<std::size_t>(std::floor(q * double(n - 1)))]; };
  s.min = v.front();
  s.max = v.back();
  s.p01 = at(0.01);
  s.median = at(0.5);
  s.mean = x.mean();
  return s;
}

double triangle_min_angle(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                          Eigen::Index f) {
  double best = std::numbers::pi;
  for (int k = 0; k < 3; ++k) {
    const Eigen::RowVector3d a = V.row(F(f, (k + 1) % 3)) - V.row(F(f, k));
    const Eigen::RowVector3d b = V.row(F(f, (k + 2) % 3)) - V.row(F(f, k));
    const double s = a.cross(b).norm(), c = a.dot(b);
    // atan2 stays accurate for small and for obtuse angles.
    const double ang = (s == 0 && c == 0) ? 0.0 : std::atan2(s, c);
    best = std::min(best, ang);
  }
  return best * 180.0 / std::numbers::pi;
}

Eigen::VectorXd triangle_min_angles(const Eigen::Ref<const MatX3d>& V,
                                    const Eigen::Ref<const MatX3i>& F) {
  Eigen::VectorXd out(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) out(f) = triangle_min_angle(V, F, f);
  return out;
}

Eigen::VectorXd triangle_aspect(const Eigen::Ref<const MatX3d>& V,
                                const Eigen::Ref<const MatX3i>& F) {
  Eigen::VectorXd out(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const double p = (b - a).norm() + (c - b).norm() + (a - c).norm();
    out(f) = p > 0 ? 12.0 * std::sqrt(3.0) * area / (p * p) : 0.0;
  }
  return out;
}

QualityReport analyze_quality(const Eigen::Ref<const MatX3d>& V,
                              const Eigen::Ref<const MatX3i>& F) {
  QualityReport q;
  q.min_angle_deg = triangle_min_angles(V, F);
  q.aspect = triangle_aspect(V, F);
  q.min_angle = summarize(q.min_angle_deg);
  q.aspect_stats = summarize(q.aspect);

  const Connectivity t = build_connectivity(F, static_cast<int>(V.rows()));
  if (t.num_edges() > 0) {
    Eigen::VectorXd len(t.num_edges());
    for (int e = 0; e < t.num_edges(); ++e) len(e) = (V.row(t.E(e, 0)) - V.row(t.E(e, 1))).norm();
    const double mean = len.mean();
    const double var = (len.array() - mean).square().mean();
    q.edge_cv = mean > 0 ? std::sqrt(var) / mean : 0.0;
  }

  MatX3d N(F.rows(), 3);
  std::vector<double> areas;
  areas.reserve(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d n =
        (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0)));
    N.row(f) = n;
    if (n.norm() > 0) areas.push_back(0.5 * n.norm());
  }
  if (!areas.empty()) {
    std::sort(areas.begin(), areas.end());
    const auto n = areas.size();
    q.area_ratio = areas.back() / areas.front();
    const double lo = areas[static_cast<std::size_t>(std::floor(0.01 * double(n - 1)))];
    const double hi = areas[static_cast<std::size_t>(std::ceil(0.99 * double(n - 1)))];
    q.area_ratio_p99_p01 = hi / lo;
  }
  for (int e = 0; e < t.num_edges(); ++e) {
    if (t.num_edge_faces(e) != 2) continue;
    ++q.interior_edges;
    const int s = t.edge_face_start[e];
    const int f0 = t.edge_faces[s], f1 = t.edge_faces[s + 1];
    double d = N.row(f0).dot(N.row(f1));
    // Faces that run the edge the same way have opposite winding: compare with one flipped.
    if (t.runs_forward(F, e, f0, t.edge_corners[s]) ==
        t.runs_forward(F, e, f1, t.edge_corners[s + 1]))
      d = -d;
    if (d < 0) ++q.folded_edges;
  }
  q.folded_edge_fraction =
      q.interior_edges > 0 ? double(q.folded_edges) / double(q.interior_edges) : 0.0;
  return q;
}

}  // namespace gg
