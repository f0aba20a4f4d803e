#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/mesh/connectivity.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/split_edges.h"

namespace {
Eigen::VectorXd areas(const gg::MatX3d& V, const gg::MatX3i& F) {
  Eigen::VectorXd a(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d u = V.row(F(f, 1)) - V.row(F(f, 0)), v = V.row(F(f, 2)) - V.row(F(f, 0));
    a(f) = 0.5 * u.cross(v).norm();
  }
  return a;
}
}  // namespace

// Splitting keeps the surface (total area, orientation) and the boundary, adds one vertex per
// split edge at its midpoint, and cuts each face by how many of its edges were split.
TEST(SplitEdges, MidpointsAreaAndOrientationKept) {
  const gg::TriMesh g = gg::make_grid(2.0, 1.0, 3, 2);
  const gg::Connectivity c = gg::build_connectivity(g.F, int(g.V.rows()));
  std::vector<bool> split(std::size_t(c.num_edges()), false);
  for (int e = 0; e < c.num_edges(); e += 2) split[std::size_t(e)] = true;
  const gg::EdgeSplit r = gg::split_edges(g.V, g.F, c, split);
  int n_split = 0;
  for (int e = 0; e < c.num_edges(); ++e) {
    if (!split[std::size_t(e)]) {
      EXPECT_EQ(r.midpoint[std::size_t(e)], -1);
      continue;
    }
    ++n_split;
    const int m = r.midpoint[std::size_t(e)];
    ASSERT_GE(m, int(g.V.rows()));
    EXPECT_LT((r.V.row(m) - 0.5 * (g.V.row(c.E(e, 0)) + g.V.row(c.E(e, 1)))).norm(), 1e-15);
  }
  EXPECT_EQ(r.V.rows(), g.V.rows() + n_split);
  EXPECT_EQ(r.V.topRows(g.V.rows()), g.V);
  // Each face gains one triangle per split edge.
  long expected_faces = 0;
  for (int f = 0; f < g.F.rows(); ++f) {
    int k = 0;
    for (int j = 0; j < 3; ++j) k += split[std::size_t(c.FE(f, j))];
    expected_faces += 1 + k;
  }
  EXPECT_EQ(r.F.rows(), expected_faces);
  const Eigen::VectorXd a0 = areas(g.V, g.F), a1 = areas(r.V, r.F);
  EXPECT_NEAR(a1.sum(), a0.sum(), 1e-12);
  EXPECT_GT(a1.minCoeff(), 0.0);
  // Same orientation everywhere (the grid's normals point along +z or all along -z).
  for (int f = 0; f < r.F.rows(); ++f) {
    const Eigen::Vector3d u = r.V.row(r.F(f, 1)) - r.V.row(r.F(f, 0)), v = r.V.row(r.F(f, 2)) - r.V.row(r.F(f, 0));
    const Eigen::Vector3d u0 = g.V.row(g.F(0, 1)) - g.V.row(g.F(0, 0)), v0 = g.V.row(g.F(0, 2)) - g.V.row(g.F(0, 0));
    EXPECT_GT(u.cross(v).z() * u0.cross(v0).z(), 0.0) << f;
  }
  // Nothing to split: the mesh comes back unchanged.
  const gg::EdgeSplit none = gg::split_edges(g.V, g.F, c, std::vector<bool>(std::size_t(c.num_edges()), false));
  EXPECT_EQ(none.F, g.F);
  EXPECT_THROW(gg::split_edges(g.V, g.F, c, {true}), gg::InvalidInputError);
}
