#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "gg/core/rng.h"
#include "gg/mesh/delaunay_2d.h"
#include "gg/mesh/polyline.h"

using P2 = Eigen::Vector2d;

TEST(Polyline, ResampleKeepsEndsAndSpacing) {
  const std::vector<P2> p = {P2(0, 0), P2(1, 0), P2(1, 2)};  // length 3
  const std::vector<P2> r = gg::resample_polyline(p, 0.1);
  ASSERT_EQ(r.size(), 31u);
  EXPECT_EQ(r.front(), p.front());
  EXPECT_EQ(r.back(), p.back());
  for (std::size_t i = 1; i < r.size(); ++i) {
    // Chords equal the spacing except the one that cuts the corner.
    const double d = (r[i] - r[i - 1]).norm();
    EXPECT_LE(d, 0.1 + 1e-12);
    EXPECT_GT(d, 0.07);
  }
}

TEST(Polyline, RoundedCornerStaysTangentAndArcIsOnTheEllipse) {
  const std::vector<P2> p = {P2(-1, 0), P2(0, 0), P2(0, 1)};  // a right angle at the origin
  const std::vector<P2> r = gg::round_corners(p, 0.2);
  ASSERT_EQ(r.size(), 2u + 25u);
  // The arc's centre is at (-0.2, 0.2) and every arc point is 0.2 from it.
  for (std::size_t i = 1; i + 1 < r.size(); ++i) EXPECT_NEAR((r[i] - P2(-0.2, 0.2)).norm(), 0.2, 1e-12);
  EXPECT_EQ(gg::round_corners(p, 0.0).size(), 3u);
  const std::vector<P2> a = gg::ellipse_arc(P2(1, 2), 3, 0.5, 0.0, std::numbers::pi, 8);
  ASSERT_EQ(a.size(), 9u);
  for (const P2& q : a) EXPECT_NEAR(std::pow((q.x() - 1) / 3, 2) + std::pow((q.y() - 2) / 0.5, 2), 1.0, 1e-12);
}

TEST(Polyline, PointInPolygonAndSegmentDistance) {
  const std::vector<P2> L = {P2(0, 0), P2(2, 0), P2(2, 1), P2(1, 1), P2(1, 2), P2(0, 2)};  // an L
  EXPECT_TRUE(gg::point_in_polygon(L, P2(0.5, 1.5)));
  EXPECT_TRUE(gg::point_in_polygon(L, P2(1.5, 0.5)));
  EXPECT_FALSE(gg::point_in_polygon(L, P2(1.5, 1.5)));
  EXPECT_FALSE(gg::point_in_polygon(L, P2(-0.1, 0.5)));
  P2 c;
  EXPECT_NEAR(gg::point_segment_distance(P2(0.5, 1), P2(0, 0), P2(1, 0), &c), 1.0, 1e-15);
  EXPECT_EQ(c, P2(0.5, 0));
  EXPECT_NEAR(gg::point_segment_distance(P2(3, 4), P2(0, 0), P2(0, 0)), 5.0, 1e-15);
  EXPECT_NEAR(gg::point_segment_distance(P2(-3, 4), P2(0, 0), P2(1, 0)), 5.0, 1e-15);
}

// The Delaunay property: no point lies strictly inside any triangle's circumcircle; triangles
// are counter-clockwise and cover the convex hull (areas sum to the hull's area).
TEST(Delaunay, EmptyCircumcirclesAndFullCoverOfTheHull) {
  gg::Rng rng(3);
  std::vector<P2> pts = {P2(0, 0), P2(1, 0), P2(1, 1), P2(0, 1)};
  for (int i = 0; i < 200; ++i) pts.emplace_back(rng.uniform(0.01, 0.99), rng.uniform(0.01, 0.99));
  const std::vector<Eigen::Vector3i> T = gg::delaunay_triangulation(pts);
  ASSERT_EQ(T.size(), 2 * pts.size() - 2 - 4);  // 2n - 2 - h with h = 4 hull points
  double area = 0.0;
  std::set<int> used;
  for (const Eigen::Vector3i& t : T) {
    const P2 &a = pts[t[0]], &b = pts[t[1]], &c = pts[t[2]];
    ASSERT_GT(gg::orient2d(a, b, c), 0.0);
    area += 0.5 * gg::orient2d(a, b, c);
    // Circumcentre.
    const double d = 2 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
    const P2 o((a.squaredNorm() * (b.y() - c.y()) + b.squaredNorm() * (c.y() - a.y()) + c.squaredNorm() * (a.y() - b.y())) / d,
               (a.squaredNorm() * (c.x() - b.x()) + b.squaredNorm() * (a.x() - c.x()) + c.squaredNorm() * (b.x() - a.x())) / d);
    const double r = (a - o).norm();
    for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_GE((pts[i] - o).norm(), r * (1 - 1e-9));
    for (int k = 0; k < 3; ++k) used.insert(t[k]);
  }
  EXPECT_NEAR(area, 1.0, 1e-12);
  EXPECT_EQ(used.size(), pts.size());
}
