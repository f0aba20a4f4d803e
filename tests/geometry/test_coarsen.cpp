#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "gg/core/errors.h"
#include "gg/geometry/closest_on_triangle.h"
#include "gg/geometry/coarsen.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/quality.h"
#include "gg/mesh/topology.h"

namespace {

using gg::MatX3d;
using gg::MatX3i;

double percentile(Eigen::VectorXd x, double q) {
  std::sort(x.data(), x.data() + x.size());
  return x[Eigen::Index(q * double(x.size() - 1))];
}

TEST(Coarsen, WellShapedCopyOfAGarmentWithItsOpeningsOnItsSurface) {
  const gg::TriMesh fine = gg::make_tshirt_mesh({.edge_length = 0.012});
  ASSERT_GT(fine.F.rows(), 10000);
  const std::optional<gg::TriMesh> coarse = gg::coarsen(fine.V, fine.F, 1500);
  ASSERT_TRUE(coarse.has_value());
  EXPECT_GT(coarse->F.rows(), 1000);
  EXPECT_LT(coarse->F.rows(), 2300);

  const gg::TopologyReport before = gg::analyze_topology(fine.V, fine.F);
  const gg::TopologyReport after = gg::analyze_topology(coarse->V, coarse->F);
  EXPECT_TRUE(after.is_manifold());
  EXPECT_TRUE(after.is_consistently_oriented());
  EXPECT_TRUE(after.degenerate_faces.empty());
  EXPECT_TRUE(after.unreferenced_vertices.empty());
  EXPECT_EQ(after.components.count, before.components.count);
  EXPECT_EQ(after.boundary_loops.size(), before.boundary_loops.size());  // neck, sleeves, hem

  // Isotropic: no slivers (edge collapses alone leave p01 near 3°).
  const Eigen::VectorXd angles = gg::triangle_min_angles(coarse->V, coarse->F);
  EXPECT_GT(percentile(angles, 0.01), 20.0);

  // Every coarse vertex lies on the fine surface (to a small fraction of the fine edge).
  double worst = 0.0;
  for (Eigen::Index v = 0; v < coarse->V.rows(); ++v) {
    const Eigen::Vector3d p = coarse->V.row(v).transpose();
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < fine.F.rows(); ++f) {
      int region;
      const Eigen::Vector3d q =
          gg::closest_on_triangle(p, fine.V.row(fine.F(f, 0)), fine.V.row(fine.F(f, 1)), fine.V.row(fine.F(f, 2)), region);
      best = std::min(best, (q - p).squaredNorm());
    }
    worst = std::max(worst, std::sqrt(best));
  }
  EXPECT_LT(worst, 0.002);
}

TEST(Coarsen, SmallMeshComesBackWithTheSameFaces) {
  const gg::TriMesh ico = gg::make_icosphere(1.0, 1);
  const std::optional<gg::TriMesh> same = gg::coarsen(ico.V, ico.F, int(ico.F.rows()) + 10);
  ASSERT_TRUE(same.has_value());
  EXPECT_EQ(same->F.rows(), ico.F.rows());
  EXPECT_EQ(same->V.rows(), ico.V.rows());
  EXPECT_NEAR(gg::triangle_min_angles(same->V, same->F).minCoeff(), gg::triangle_min_angles(ico.V, ico.F).minCoeff(), 1e-12);
  // A closed surface stays closed.
  const gg::TriMesh sphere = gg::make_icosphere(1.0, 4);
  const std::optional<gg::TriMesh> c = gg::coarsen(sphere.V, sphere.F, 500);
  ASSERT_TRUE(c.has_value());
  const gg::TopologyReport t = gg::analyze_topology(c->V, c->F);
  EXPECT_TRUE(t.boundary_loops.empty());
  EXPECT_EQ(t.euler_characteristic, 2);
}

TEST(Coarsen, RefusesWhatIsNotAnOrientedManifold) {
  MatX3d V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  MatX3i fan(3, 3);  // three faces on the edge 0-1
  fan << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  EXPECT_FALSE(gg::coarsen(V, fan, 1).has_value());
  MatX3i flipped(2, 3);  // two faces running their shared edge the same way
  flipped << 0, 1, 2, 0, 1, 3;
  EXPECT_FALSE(gg::coarsen(V, flipped, 1).has_value());
  MatX3i repeated(1, 3);
  repeated << 0, 0, 1;
  EXPECT_FALSE(gg::coarsen(V, repeated, 1).has_value());
  MatX3d B(5, 3);  // a bow tie: two triangles meeting at vertex 0 only
  B << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0;
  MatX3i bow(2, 3);
  bow << 0, 1, 2, 0, 3, 4;
  EXPECT_FALSE(gg::coarsen(B, bow, 1).has_value());
  MatX3i ok(1, 3);
  ok << 0, 1, 2;
  EXPECT_THROW(gg::coarsen(V, ok, 0), gg::InvalidInputError);
}

}  // namespace
