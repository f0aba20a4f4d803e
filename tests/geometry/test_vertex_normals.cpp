#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "gg/geometry/vertex_normals.h"
#include "gg/mesh/primitives.h"

// On a sphere the area-weighted vertex normal is close to the radial direction; on a flat sheet
// it is the sheet's normal exactly; a vertex no face uses gets the zero row.
TEST(VertexNormals, RadialOnASphereExactOnAPlaneZeroWhenUnused) {
  const gg::TriMesh s = gg::make_icosphere(2.0, 3);
  const gg::MatX3d N = gg::vertex_normals(s.V, s.F);
  ASSERT_EQ(N.rows(), s.V.rows());
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    EXPECT_NEAR(N.row(i).norm(), 1.0, 1e-12);
    EXPECT_GT(N.row(i).dot(s.V.row(i).normalized()), 0.999) << i;
  }
  gg::TriMesh g = gg::make_grid(1.0, 2.0, 3, 4);
  g.V.conservativeResize(g.V.rows() + 1, 3);
  g.V.row(g.V.rows() - 1) << 5, 5, 5;
  const gg::MatX3d NG = gg::vertex_normals(g.V, g.F);
  const Eigen::RowVector3d n0 = NG.row(0);
  for (Eigen::Index i = 0; i + 1 < NG.rows(); ++i) EXPECT_LT((NG.row(i) - n0).norm(), 1e-12);
  EXPECT_NEAR(std::abs(n0.z()), 1.0, 1e-12);
  EXPECT_EQ(NG.row(NG.rows() - 1).norm(), 0.0);

  // Area weighting: a large and a tiny face meeting at a vertex, at right angles.
  gg::MatX3d V(5, 3);
  V << 0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 0, 0.1, 0.1, 0, 0;
  gg::MatX3i F(2, 3);
  F << 0, 1, 2, 0, 3, 4;  // normals +z (area 50) and +y (area 0.005)
  const gg::MatX3d NW = gg::vertex_normals(V, F);
  EXPECT_GT(NW(0, 2), 0.9999);
  EXPECT_GT(NW(0, 1), 0.0);
}
