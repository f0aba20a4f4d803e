#include <gtest/gtest.h>

#include <cmath>

#include "gg/mesh/primitives.h"
#include "gg/mesh/quality.h"

namespace gg {
namespace {

TEST(Quality, RightIsoscelesGrid) {
  const TriMesh m = make_grid(1.0, 1.0, 6, 6);
  const QualityReport q = analyze_quality(m.V, m.F);
  EXPECT_NEAR(q.min_angle.min, 45.0, 1e-9);
  EXPECT_NEAR(q.min_angle.max, 45.0, 1e-9);
  EXPECT_NEAR(q.min_angle.p01, 45.0, 1e-9);
  // Right isosceles: 12 sqrt3 (1/2) / (2 + sqrt2)^2.
  const double expect = 6.0 * std::sqrt(3.0) / std::pow(2.0 + std::sqrt(2.0), 2);
  EXPECT_NEAR(q.aspect_stats.median, expect, 1e-12);
  EXPECT_NEAR(q.area_ratio, 1.0, 1e-9);
  EXPECT_EQ(q.folded_edges, 0);
  // Edge lengths: 84 of length 1/6 and 36 diagonals sqrt2/6.
  const double a = 1.0, b = std::sqrt(2.0);
  const double mean = (84 * a + 36 * b) / 120, var = (84 * a * a + 36 * b * b) / 120 - mean * mean;
  EXPECT_NEAR(q.edge_cv, std::sqrt(var) / mean, 1e-12);
  EXPECT_EQ(q.interior_edges, 120 - 24);
}

TEST(Quality, EquilateralTriangle) {
  MatX3d V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0.5, std::sqrt(3.0) / 2, 0;
  MatX3i F(1, 3);
  F << 0, 1, 2;
  EXPECT_NEAR(triangle_min_angles(V, F)(0), 60.0, 1e-12);
  EXPECT_NEAR(triangle_aspect(V, F)(0), 1.0, 1e-12);
}

TEST(Quality, DegenerateTriangleHasZeroQuality) {
  MatX3d V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  MatX3i F(1, 3);
  F << 0, 1, 2;
  EXPECT_NEAR(triangle_min_angles(V, F)(0), 0.0, 1e-12);
  EXPECT_NEAR(triangle_aspect(V, F)(0), 0.0, 1e-12);
}

TEST(Quality, VertexPushedThroughTheSheetFoldsEdges) {
  TriMesh m = make_grid(1.0, 1.0, 4, 4);
  // Centre vertex (2,2) of the 5x5 grid moved far below and sideways so its fan flips over.
  m.V.row(12) << 0.4, 0.0, -0.01;
  const QualityReport q = analyze_quality(m.V, m.F);
  EXPECT_GT(q.folded_edges, 0);
  EXPECT_NEAR(q.folded_edge_fraction, double(q.folded_edges) / q.interior_edges, 1e-15);
  const TriMesh flat = make_grid(1.0, 1.0, 4, 4);
  EXPECT_EQ(analyze_quality(flat.V, flat.F).folded_edges, 0);
}

TEST(Quality, SummaryPercentiles) {
  Eigen::VectorXd x(101);
  for (int i = 0; i <= 100; ++i) x(i) = 100 - i;
  const StatSummary s = summarize(x);
  EXPECT_EQ(s.min, 0);
  EXPECT_EQ(s.p01, 1);
  EXPECT_EQ(s.median, 50);
  EXPECT_EQ(s.max, 100);
  EXPECT_NEAR(s.mean, 50, 1e-12);
}

TEST(Quality, AreaRatio) {
  MatX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 3, 3, 0;
  MatX3i F(2, 3);
  F << 0, 1, 2, 1, 3, 2;
  const QualityReport q = analyze_quality(V, F);
  EXPECT_NEAR(q.area_ratio, 2.5 / 0.5, 1e-12);
}

}  // namespace
}  // namespace gg
