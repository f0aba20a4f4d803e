#include <gtest/gtest.h>

#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/topology.h"

TEST(Loft, IsWatertightSphereTopology) {
  const gg::TriMesh m = gg::make_loft({{0, 0.3, 0.2}, {0.5, 0.4, 0.3}, {1.0, 0.2, 0.2}}, 16, 3);
  const gg::TopologyReport t = gg::analyze_topology(m.V, m.F);
  EXPECT_TRUE(t.boundary_loops.empty());
  EXPECT_TRUE(t.is_manifold());
  EXPECT_TRUE(t.is_consistently_oriented());
  EXPECT_EQ(t.euler_characteristic, 2);
}

TEST(CloseOpenings, TubeBecomesClosedAndOriented) {
  const gg::TriMesh tube = gg::make_tube(0.5, 1.0, 12, 3);
  const gg::TriMesh closed = gg::close_openings(tube);
  const gg::TopologyReport t = gg::analyze_topology(closed.V, closed.F);
  EXPECT_TRUE(t.boundary_loops.empty());
  EXPECT_TRUE(t.is_manifold());
  EXPECT_TRUE(t.is_consistently_oriented());
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_EQ(closed.num_vertices(), tube.num_vertices() + 2);
}
