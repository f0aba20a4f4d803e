#include <gtest/gtest.h>

#include "gg/core/parallel.h"
#include "gg/geometry/self_intersections.h"
#include "gg/mesh/primitives.h"

namespace gg {
namespace {

using V3 = Eigen::Vector3d;

TEST(TriTri, CrossingAndSeparated) {
  const V3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_TRUE(triangles_intersect(a, b, c, V3(0.2, 0.2, -1), V3(0.3, 0.2, 1), V3(0.2, 0.3, 1)));
  EXPECT_FALSE(triangles_intersect(a, b, c, V3(0.2, 0.2, 0.1), V3(0.3, 0.2, 1), V3(0.2, 0.3, 1)));
  // Plane crossed, but the crossing segment misses the triangle.
  EXPECT_FALSE(triangles_intersect(a, b, c, V3(2, 2, -1), V3(3, 2, 1), V3(2, 3, 1)));
  // Touching at a point counts.
  EXPECT_TRUE(triangles_intersect(a, b, c, V3(0.2, 0.2, 0), V3(0.3, 0.2, 1), V3(0.2, 0.3, 1)));
}

TEST(TriTri, Coplanar) {
  const V3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_TRUE(triangles_intersect(a, b, c, V3(0.1, 0.1, 0), V3(0.2, 0.1, 0), V3(0.1, 0.2, 0)));
  EXPECT_TRUE(triangles_intersect(a, b, c, V3(0.5, -0.5, 0), V3(0.5, 2, 0), V3(2, 0, 0)));
  EXPECT_FALSE(triangles_intersect(a, b, c, V3(1, 1, 0), V3(2, 1, 0), V3(1, 2, 0)));
}

TEST(TriTri, SharingOneVertex) {
  const V3 s(0, 0, 0), a1(1, 0, 0), a2(0, 1, 0);
  // Fan neighbours that only meet at s.
  EXPECT_FALSE(triangles_intersect_sharing_vertex(s, a1, a2, V3(-1, 0, 0), V3(0, -1, 0)));
  EXPECT_FALSE(triangles_intersect_sharing_vertex(s, a1, a2, V3(-1, 0, 0.2), V3(-1, 1, -0.3)));
  // A triangle leaving s through the inside of the first one.
  EXPECT_TRUE(triangles_intersect_sharing_vertex(s, a1, a2, V3(0.5, 0.5, -1), V3(0.5, 0.5, 1)));
  // Same plane side, crossing the plane outside the first triangle's wedge.
  EXPECT_FALSE(triangles_intersect_sharing_vertex(s, a1, a2, V3(-0.5, -0.5, -1), V3(-0.5, -0.5, 1)));
  // Coplanar: overlapping wedges, identical wedges, wedges sharing only a ray.
  EXPECT_TRUE(triangles_intersect_sharing_vertex(s, a1, a2, V3(1, 1, 0), V3(2, 0.5, 0)));
  EXPECT_TRUE(triangles_intersect_sharing_vertex(s, a1, a2, V3(2, 0, 0), V3(0, 2, 0)));
  EXPECT_FALSE(triangles_intersect_sharing_vertex(s, a1, a2, V3(1, 0, 0), V3(0, -1, 0)));
}

MatX3d offset(const MatX3d& V, double dx) { return V.rowwise() + Eigen::RowVector3d(dx, 0, 0); }

TEST(SelfIntersections, IcosphereIsClean) {
  const TriMesh m = make_icosphere(1.0, 3);
  EXPECT_EQ(count_self_intersections(m.V, m.F), 0);
  const TriMesh uv = make_sphere(1.0, 24, 12);
  EXPECT_EQ(count_self_intersections(uv.V, uv.F), 0);
  const TriMesh g = make_grid(1.0, 1.0, 8, 8);
  EXPECT_EQ(count_self_intersections(g.V, g.F), 0);
}

TEST(SelfIntersections, InterpenetratingSpheres) {
  const TriMesh a = make_icosphere(1.0, 2);
  MatX3d V(2 * a.V.rows(), 3);
  MatX3i F(2 * a.F.rows(), 3);
  V << a.V, offset(a.V, 1.0);
  F << a.F, (a.F.array() + int(a.V.rows())).matrix();
  const auto pairs = self_intersecting_pairs(V, F);
  EXPECT_GT(pairs.size(), 10u);
  for (const auto& [i, j] : pairs) {
    EXPECT_LT(i, a.num_faces());  // always one face of each sphere
    EXPECT_GE(j, a.num_faces());
  }
  EXPECT_TRUE(std::is_sorted(pairs.begin(), pairs.end()));
  // Far apart: none.
  V << a.V, offset(a.V, 3.0);
  EXPECT_EQ(count_self_intersections(V, F), 0);
}

TEST(SelfIntersections, FoldedSheetCrossesItself) {
  // A strip folded back through itself: the second half dips through the first.
  TriMesh m = make_grid(2.0, 1.0, 8, 4);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double x = m.V(v, 0);
    if (x > 0) m.V.row(v) << -x, m.V(v, 1), 0.3 * std::sin(3.0 * x) - 0.1;
  }
  EXPECT_GT(count_self_intersections(m.V, m.F), 0);
}

TEST(SelfIntersections, DeterministicAcrossThreadCounts) {
  const TriMesh a = make_icosphere(1.0, 3);
  MatX3d V(2 * a.V.rows(), 3);
  MatX3i F(2 * a.F.rows(), 3);
  V << a.V, offset(a.V, 0.7);
  F << a.F, (a.F.array() + int(a.V.rows())).matrix();
  set_num_threads(1);
  const auto one = self_intersecting_pairs(V, F);
  set_num_threads(0);
  const auto many = self_intersecting_pairs(V, F);
  EXPECT_EQ(one, many);
  EXPECT_FALSE(one.empty());
}

}  // namespace
}  // namespace gg
