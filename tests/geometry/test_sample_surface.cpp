#include <gtest/gtest.h>

#include "gg/core/errors.h"
#include "gg/core/rng.h"
#include "gg/geometry/sample_surface.h"
#include "gg/mesh/primitives.h"

namespace {

// Two triangles of areas 1/2 and 3/2 (the second is three times the first).
gg::TriMesh two_triangles() {
  gg::TriMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0,  //
      5, 0, 0, 8, 0, 0, 5, 0, 1;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 3, 4, 5;
  return m;
}

}  // namespace

TEST(SampleSurface, DeterministicForASeed) {
  const gg::TriMesh m = gg::make_icosphere(1.0, 2);
  gg::Rng a(7), b(7), c(8);
  const auto sa = gg::sample_surface(m.V, m.F, 500, a);
  const auto sb = gg::sample_surface(m.V, m.F, 500, b);
  const auto sc = gg::sample_surface(m.V, m.F, 500, c);
  EXPECT_EQ(sa.face, sb.face);
  EXPECT_EQ(sa.bary, sb.bary);
  EXPECT_EQ(sa.points, sb.points);
  EXPECT_NE(sa.bary, sc.bary);
}

TEST(SampleSurface, ValidBarycentricsPointsAndFaceOrder) {
  const gg::TriMesh m = gg::make_tube(0.5, 2.0, 12, 5);
  gg::Rng rng(3);
  const auto s = gg::sample_surface(m.V, m.F, 2000, rng);
  ASSERT_EQ(s.size(), 2000);
  ASSERT_EQ(s.bary.rows(), 2000);
  for (int i = 0; i < s.size(); ++i) {
    ASSERT_GE(s.face(i), 0);
    ASSERT_LT(s.face(i), m.num_faces());
    if (i > 0) {
      ASSERT_LE(s.face(i - 1), s.face(i));
    }
    EXPECT_GE(s.bary.row(i).minCoeff(), 0.0);
    EXPECT_NEAR(s.bary.row(i).sum(), 1.0, 1e-12);
    const Eigen::RowVector3d p = s.bary(i, 0) * m.V.row(m.F(s.face(i), 0)) +
                                 s.bary(i, 1) * m.V.row(m.F(s.face(i), 1)) +
                                 s.bary(i, 2) * m.V.row(m.F(s.face(i), 2));
    EXPECT_LT((p - s.points.row(i)).norm(), 1e-12);
    // Points of a tube lie on its cylinder (up to the chord sagitta of 12 segments).
    const double radius = std::hypot(p.x(), p.z());
    EXPECT_LE(radius, 0.5 + 1e-12);
    EXPECT_GE(radius, 0.5 * std::cos(M_PI / 12) - 1e-12);
  }
  EXPECT_EQ(gg::sample_points(m.V, m.F, s.face, s.bary), s.points);
}

TEST(SampleSurface, AreaWeightedAndUniformInsideFaces) {
  const gg::TriMesh m = two_triangles();
  gg::Rng rng(11);
  const int n = 40000;
  const auto s = gg::sample_surface(m.V, m.F, n, rng);
  const int on_small = static_cast<int>((s.face.array() == 0).count());
  // Expected 1/4; the standard deviation of the fraction is about 0.002.
  EXPECT_NEAR(double(on_small) / n, 0.25, 0.01);
  // Uniform inside a triangle: mean barycentrics 1/3 each.
  const Eigen::RowVector3d mean = s.bary.colwise().mean();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mean(k), 1.0 / 3.0, 0.01);
}

TEST(SampleSurface, NeverSamplesDegenerateFaces) {
  gg::TriMesh m = two_triangles();
  // Insert zero-area faces at the start, between and at the end.
  gg::MatX3i F(5, 3);
  F << 0, 0, 1, 0, 1, 2, 3, 3, 3, 3, 4, 5, 4, 4, 5;
  gg::Rng rng(5);
  const auto s = gg::sample_surface(m.V, F, 5000, rng);
  for (int i = 0; i < s.size(); ++i) EXPECT_TRUE(s.face(i) == 1 || s.face(i) == 3) << s.face(i);
}

TEST(SampleSurface, ScatterIsTheTransposeOfInterpolation) {
  // For E = sum_i <c_i, p_i> the gradient is sum_i b_ik c_i on the face's vertices:
  // <dE/dV, W> must equal <c, sample_points(W)> for any W (linearity).
  const gg::TriMesh m = gg::make_icosphere(1.0, 1);
  gg::Rng rng(2);
  const auto s = gg::sample_surface(m.V, m.F, 300, rng);
  gg::MatX3d C = gg::MatX3d::Random(300, 3);
  gg::MatX3d W = gg::MatX3d::Random(m.V.rows(), 3);
  gg::MatX3d G = gg::MatX3d::Zero(m.V.rows(), 3);
  gg::scatter_sample_gradient(m.F, s.face, s.bary, C, G);
  const double lhs = (G.array() * W.array()).sum();
  const double rhs = (C.array() * gg::sample_points(W, m.F, s.face, s.bary).array()).sum();
  EXPECT_NEAR(lhs, rhs, 1e-10 * std::abs(rhs) + 1e-12);
}

TEST(SampleSurface, RejectsBadInput) {
  const gg::TriMesh m = two_triangles();
  gg::Rng rng(1);
  EXPECT_THROW(gg::sample_surface(m.V, m.F, -1, rng), gg::InvalidInputError);
  gg::MatX3i bad = m.F;
  bad(1, 2) = 6;
  EXPECT_THROW(gg::sample_surface(m.V, bad, 10, rng), gg::InvalidInputError);
  gg::MatX3i flat(1, 3);
  flat << 0, 1, 1;
  EXPECT_THROW(gg::sample_surface(m.V, flat, 10, rng), gg::InvalidInputError);
  EXPECT_EQ(gg::sample_surface(m.V, flat, 0, rng).size(), 0);
}
