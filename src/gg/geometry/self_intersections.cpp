#include "gg/geometry/self_intersections.h"

#include <algorithm>
#include <cmath>

#include "gg/core/parallel.h"
#include "gg/geometry/bvh.h"
#include "gg/mesh/topology.h"

namespace gg {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

constexpr double kRelEps = 1e-12;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double orient2(const Vec2& a, const Vec2& b, const Vec2& c) { return cross2(b - a, c - a); }

int sign_eps(double x, double eps) { return x > eps ? 1 : (x < -eps ? -1 : 0); }

// Drops the coordinate where the normal is largest.
void projection_axes(const Vec3& n, int& i0, int& i1) {
  const Vec3 a = n.cwiseAbs();
  if (a.x() >= a.y() && a.x() >= a.z()) {
    i0 = 1, i1 = 2;
  } else if (a.y() >= a.z()) {
    i0 = 0, i1 = 2;
  } else {
    i0 = 0, i1 = 1;
  }
}

bool on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

bool segments_intersect_2d(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d, double eps) {
  const int o1 = sign_eps(orient2(a, b, c), eps), o2 = sign_eps(orient2(a, b, d), eps);
  const int o3 = sign_eps(orient2(c, d, a), eps), o4 = sign_eps(orient2(c, d, b), eps);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  if (o1 == 0 && on_segment(a, b, c)) return true;
  if (o2 == 0 && on_segment(a, b, d)) return true;
  if (o3 == 0 && on_segment(c, d, a)) return true;
  if (o4 == 0 && on_segment(c, d, b)) return true;
  return false;
}

bool point_in_triangle_2d(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c, double eps) {
  const int s0 = sign_eps(orient2(a, b, p), eps), s1 = sign_eps(orient2(b, c, p), eps),
            s2 = sign_eps(orient2(c, a, p), eps);
  return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

bool coplanar_triangles_intersect(const Vec3& n, const Vec3 (&p)[3], const Vec3 (&q)[3],
                                  double scale) {
  int i0 = 0, i1 = 1;
  projection_axes(n, i0, i1);
  Vec2 a[3], b[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = Vec2(p[k][i0], p[k][i1]);
    b[k] = Vec2(q[k][i0], q[k][i1]);
  }
  const double eps = kRelEps * scale * scale;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (segments_intersect_2d(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3], eps)) return true;
  return point_in_triangle_2d(a[0], b[0], b[1], b[2], eps) ||
         point_in_triangle_2d(b[0], a[0], a[1], a[2], eps);
}

// Interval where the line of the two planes crosses a triangle, as projections onto that line's
// dominant axis. Returns false when all three distances are zero (coplanar).
bool plane_interval(const double (&v)[3], const double (&d)[3], double& lo, double& hi) {
  int lone;
  if (d[0] * d[1] > 0) {
    lone = 2;
  } else if (d[0] * d[2] > 0) {
    lone = 1;
  } else if (d[1] * d[2] > 0 || d[0] != 0) {
    lone = 0;
  } else if (d[1] != 0) {
    lone = 1;
  } else if (d[2] != 0) {
    lone = 2;
  } else {
    return false;
  }
  const int a = (lone + 1) % 3, b = (lone + 2) % 3;
  const double t0 = v[lone] + (v[a] - v[lone]) * d[lone] / (d[lone] - d[a]);
  const double t1 = v[lone] + (v[b] - v[lone]) * d[lone] / (d[lone] - d[b]);
  lo = std::min(t0, t1);
  hi = std::max(t0, t1);
  return true;
}

double size_of(const Vec3 (&p)[3], const Vec3 (&q)[3]) {
  double s = 0;
  for (int k = 0; k < 3; ++k) {
    s = std::max(s, (p[k] - p[(k + 1) % 3]).norm());
    s = std::max(s, (q[k] - q[(k + 1) % 3]).norm());
  }
  return s;
}

}  // namespace

bool triangles_intersect(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& q0,
                         const Vec3& q1, const Vec3& q2) {
  const Vec3 p[3] = {p0, p1, p2}, q[3] = {q0, q1, q2};
  const double scale = size_of(p, q);
  const Vec3 n2 = (q1 - q0).cross(q2 - q0);
  const double eps2 = kRelEps * n2.norm() * scale;
  double dp[3];
  for (int k = 0; k < 3; ++k) {
    dp[k] = n2.dot(p[k] - q0);
    if (std::abs(dp[k]) <= eps2) dp[k] = 0;
  }
  if ((dp[0] > 0 && dp[1] > 0 && dp[2] > 0) || (dp[0] < 0 && dp[1] < 0 && dp[2] < 0)) return false;
  const Vec3 n1 = (p1 - p0).cross(p2 - p0);
  const double eps1 = kRelEps * n1.norm() * scale;
  double dq[3];
  for (int k = 0; k < 3; ++k) {
    dq[k] = n1.dot(q[k] - p0);
    if (std::abs(dq[k]) <= eps1) dq[k] = 0;
  }
  if ((dq[0] > 0 && dq[1] > 0 && dq[2] > 0) || (dq[0] < 0 && dq[1] < 0 && dq[2] < 0)) return false;
  if (dp[0] == 0 && dp[1] == 0 && dp[2] == 0) return coplanar_triangles_intersect(n1, p, q, scale);
  const Vec3 dir = n1.cross(n2);
  int axis = 0;
  dir.cwiseAbs().maxCoeff(&axis);
  const double vp[3] = {p0[axis], p1[axis], p2[axis]}, vq[3] = {q0[axis], q1[axis], q2[axis]};
  double lo1, hi1, lo2, hi2;
  if (!plane_interval(vp, dp, lo1, hi1) || !plane_interval(vq, dq, lo2, hi2)) {
    return coplanar_triangles_intersect(n1, p, q, scale);
  }
  return !(hi1 < lo2 || hi2 < lo1);
}

bool triangles_intersect_sharing_vertex(const Vec3& s, const Vec3& a1, const Vec3& a2,
                                        const Vec3& b1, const Vec3& b2) {
  const Vec3 p[3] = {s, a1, a2}, q[3] = {s, b1, b2};
  const double scale = size_of(p, q);
  const Vec3 n1 = (a1 - s).cross(a2 - s), n2 = (b1 - s).cross(b2 - s);
  const double eps1 = kRelEps * n1.norm() * scale, eps2 = kRelEps * n2.norm() * scale;
  double da1 = n2.dot(a1 - s), da2 = n2.dot(a2 - s);
  double db1 = n1.dot(b1 - s), db2 = n1.dot(b2 - s);
  if (std::abs(da1) <= eps2) da1 = 0;
  if (std::abs(da2) <= eps2) da2 = 0;
  if (std::abs(db1) <= eps1) db1 = 0;
  if (std::abs(db2) <= eps1) db2 = 0;
  if (da1 == 0 && da2 == 0) {
    // Coplanar: the triangles overlap beyond s iff their corner wedges at s overlap.
    int i0 = 0, i1 = 1;
    projection_axes(n1, i0, i1);
    auto v2 = [&](const Vec3& x) { return Vec2(x[i0] - s[i0], x[i1] - s[i1]); };
    const Vec2 u1 = v2(a1), u2 = v2(a2), w1 = v2(b1), w2 = v2(b2);
    const double eps = kRelEps * scale * scale;
    auto inside = [&](const Vec2& e1, const Vec2& e2, const Vec2& x) {
      const int o = sign_eps(cross2(e1, e2), eps);
      return o != 0 && sign_eps(cross2(e1, x), eps) == o && sign_eps(cross2(x, e2), eps) == o;
    };
    const Vec2 bis = u1.normalized() + u2.normalized();
    return inside(u1, u2, w1) || inside(u1, u2, w2) || inside(w1, w2, u1) || inside(w1, w2, u2) ||
           inside(w1, w2, bis);
  }
  if (da1 * da2 > 0 || db1 * db2 > 0) return false;
  // Far end of each triangle's crossing with the other's plane (the near end is s).
  auto far_end = [](const Vec3& x1, const Vec3& x2, double d1, double d2) -> Vec3 {
    if (d1 == 0 && d2 == 0) return (x1 + x2) * 0.5;  // not reached for the non-coplanar triangle
    if (d1 == 0) return x1;
    if (d2 == 0) return x2;
    return x1 + (x2 - x1) * (d1 / (d1 - d2));
  };
  if (db1 == 0 && db2 == 0) return false;  // unreachable: coplanar is symmetric
  const Vec3 dir = n1.cross(n2);
  const double ta = dir.dot(far_end(a1, a2, da1, da2) - s);
  const double tb = dir.dot(far_end(b1, b2, db1, db2) - s);
  const double eps = kRelEps * dir.norm() * scale;
  return (ta > eps && tb > eps) || (ta < -eps && tb < -eps);
}

std::vector<std::pair<int, int>> self_intersecting_pairs(const Eigen::Ref<const MatX3d>& V,
                                                         const Eigen::Ref<const MatX3i>& F) {
  const int nf = static_cast<int>(F.rows());
  std::vector<char> skip(nf, 0);
  for (int f : degenerate_faces(V, F)) skip[f] = 1;
  const TriangleBvh bvh(V, F);
  const std::size_t chunk = 512;
  const std::size_t nc = num_chunks(static_cast<std::size_t>(nf), chunk);
  std::vector<std::vector<std::pair<int, int>>> found(nc);
  parallel_chunks(static_cast<std::size_t>(nf), chunk, [&](std::size_t c, std::size_t b, std::size_t e) {
    std::vector<int> cand;
    for (std::size_t ii = b; ii < e; ++ii) {
      const int i = static_cast<int>(ii);
      if (skip[i]) continue;
      cand.clear();
      bvh.for_each_overlap(bvh.face_box(i), [&](int j) {
        if (j > i && !skip[j]) cand.push_back(j);
      });
      std::sort(cand.begin(), cand.end());
      const Vec3 p[3] = {V.row(F(i, 0)).transpose(), V.row(F(i, 1)).transpose(),
                         V.row(F(i, 2)).transpose()};
      for (int j : cand) {
        int shared = 0, si = -1, sj = -1;
        for (int a = 0; a < 3; ++a)
          for (int bb = 0; bb < 3; ++bb)
            if (F(i, a) == F(j, bb)) ++shared, si = a, sj = bb;
        bool hit = false;
        if (shared == 0) {
          hit = triangles_intersect(p[0], p[1], p[2], V.row(F(j, 0)).transpose(),
                                    V.row(F(j, 1)).transpose(), V.row(F(j, 2)).transpose());
        } else if (shared == 1) {
          hit = triangles_intersect_sharing_vertex(
              p[si], p[(si + 1) % 3], p[(si + 2) % 3], V.row(F(j, (sj + 1) % 3)).transpose(),
              V.row(F(j, (sj + 2) % 3)).transpose());
        }
        if (hit) found[c].emplace_back(i, j);
      }
    }
  });
  std::vector<std::pair<int, int>> out;
  for (auto& v : found) out.insert(out.end(), v.begin(), v.end());
  return out;
}

int count_self_intersections(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F) {
  return static_cast<int>(self_intersecting_pairs(V, F).size());
}

}  // namespace gg
