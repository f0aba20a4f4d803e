#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gg/core/errors.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/topology.h"

namespace gg {
namespace {

// Exact perimeter of the regular polygon a tube rim forms.
double polygon_perimeter(double r, int n) { return 2.0 * n * r * std::sin(std::numbers::pi / n); }
double polygon_area(double r, int n) {
  return 0.5 * n * r * r * std::sin(2.0 * std::numbers::pi / n);
}

TEST(Topology, GridIsADiskWithOneLoop) {
  const TriMesh m = make_grid(2.0, 1.0, 4, 3);
  const TopologyReport r = analyze_topology(m.V, m.F);
  EXPECT_EQ(r.euler_characteristic, 1);
  ASSERT_EQ(r.boundary_loops.size(), 1u);
  EXPECT_NEAR(r.boundary_loops[0].perimeter, 6.0, 1e-12);
  EXPECT_NEAR(r.boundary_loops[0].area, 2.0, 1e-12);
  EXPECT_EQ(r.boundary_loops[0].vertices.size(), 14u);
  EXPECT_EQ(r.boundary_edges.size(), 14u);
  EXPECT_EQ(r.num_edges, 4 * 4 + 5 * 3 + 12);
  EXPECT_TRUE(r.is_manifold());
  EXPECT_TRUE(r.is_consistently_oriented());
  EXPECT_EQ(r.components.count, 1);
}

TEST(Topology, LoopFollowsFaceOrientation) {
  // The grid faces are counter-clockwise seen from +Z, so the outer loop's vector area is +Z.
  const TriMesh m = make_grid(1.0, 1.0, 3, 3);
  const auto loops = boundary_loops(m.V, m.F);
  ASSERT_EQ(loops.size(), 1u);
  const Eigen::Vector3d a = polygon_vector_area(m.V, loops[0].vertices);
  EXPECT_NEAR(a.z(), 1.0, 1e-12);
  // Every step of the loop is a face's own edge direction.
  const auto& l = loops[0].vertices;
  for (std::size_t i = 0; i < l.size(); ++i) {
    const int u = l[i], v = l[(i + 1) % l.size()];
    bool found = false;
    for (int f = 0; f < m.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) found |= m.F(f, k) == u && m.F(f, (k + 1) % 3) == v;
    EXPECT_TRUE(found) << u << "->" << v;
  }
}

TEST(Topology, PlaneWithHoleHasTwoLoops) {
  const TriMesh m = make_plane_with_hole(2.0, 1.0, 8);
  const TopologyReport r = analyze_topology(m.V, m.F);
  EXPECT_EQ(r.euler_characteristic, 0);
  ASSERT_EQ(r.boundary_loops.size(), 2u);
  std::vector<double> p = {r.boundary_loops[0].perimeter, r.boundary_loops[1].perimeter};
  std::sort(p.begin(), p.end());
  EXPECT_NEAR(p[0], 4.0, 1e-12);
  EXPECT_NEAR(p[1], 8.0, 1e-12);
  std::vector<double> a = {r.boundary_loops[0].area, r.boundary_loops[1].area};
  std::sort(a.begin(), a.end());
  EXPECT_NEAR(a[0], 1.0, 1e-12);
  EXPECT_NEAR(a[1], 4.0, 1e-12);
  EXPECT_TRUE(r.unreferenced_vertices.empty());
}

TEST(Topology, TubeHasTwoRegularPolygonRims) {
  const int n = 24;
  const TriMesh m = make_tube(0.3, 1.0, n, 5);
  const TopologyReport r = analyze_topology(m.V, m.F);
  EXPECT_EQ(r.euler_characteristic, 0);
  ASSERT_EQ(r.boundary_loops.size(), 2u);
  for (const auto& l : r.boundary_loops) {
    EXPECT_EQ(l.vertices.size(), std::size_t(n));
    EXPECT_NEAR(l.perimeter, polygon_perimeter(0.3, n), 1e-12);
    EXPECT_NEAR(l.area, polygon_area(0.3, n), 1e-12);
  }
  // Outward-facing tube: the two rims run in opposite directions about the Y axis.
  const double a0 = polygon_vector_area(m.V, r.boundary_loops[0].vertices).y();
  const double a1 = polygon_vector_area(m.V, r.boundary_loops[1].vertices).y();
  EXPECT_LT(a0 * a1, 0.0);
}

TEST(Topology, ClosedSpheres) {
  const TriMesh ico = make_icosphere(1.0, 2);
  TopologyReport r = analyze_topology(ico.V, ico.F);
  EXPECT_EQ(r.euler_characteristic, 2);
  EXPECT_TRUE(r.boundary_loops.empty());
  EXPECT_TRUE(r.boundary_edges.empty());
  EXPECT_TRUE(r.is_manifold());
  const TriMesh uv = make_sphere(1.0, 16, 8);
  r = analyze_topology(uv.V, uv.F);
  EXPECT_EQ(r.euler_characteristic, 2);
  EXPECT_TRUE(r.is_consistently_oriented());
}

TEST(Topology, TwoDisjointSpheresAreTwoComponents) {
  const TriMesh a = make_icosphere(1.0, 1);
  MatX3d V(2 * a.V.rows(), 3);
  MatX3i F(2 * a.F.rows(), 3);
  V << a.V, (a.V.rowwise() + Eigen::RowVector3d(5, 0, 0));
  F << a.F, (a.F.array() + int(a.V.rows())).matrix();
  const TopologyReport r = analyze_topology(V, F);
  EXPECT_EQ(r.components.count, 2);
  EXPECT_EQ(r.euler_characteristic, 4);
  for (int f = 0; f < a.num_faces(); ++f) {
    EXPECT_EQ(r.components.face_component(f), 0);
    EXPECT_EQ(r.components.face_component(f + a.num_faces()), 1);
  }
  EXPECT_EQ(r.components.vertex_component(0), 0);
  EXPECT_EQ(r.components.vertex_component(a.num_vertices()), 1);
}

TEST(Topology, ThreeFacesOnOneEdgeAreNonManifold) {
  MatX3d V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  MatX3i F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  const TopologyReport r = analyze_topology(V, F);
  ASSERT_EQ(r.nonmanifold_edges.size(), 1u);
  EXPECT_EQ(r.edges.E(r.nonmanifold_edges[0], 0), 0);
  EXPECT_EQ(r.edges.E(r.nonmanifold_edges[0], 1), 1);
  EXPECT_EQ(r.edges.num_edge_faces(r.nonmanifold_edges[0]), 3);
  EXPECT_FALSE(r.is_edge_manifold());
  EXPECT_EQ(r.components.count, 1);
}

TEST(Topology, InconsistentOrientationIsReported) {
  MatX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0;
  MatX3i F(2, 3);
  F << 0, 1, 2, 1, 2, 3;  // both run 1->2
  const TopologyReport r = analyze_topology(V, F);
  EXPECT_TRUE(r.nonmanifold_edges.empty());
  ASSERT_EQ(r.inconsistent_edges.size(), 1u);
  EXPECT_FALSE(r.is_consistently_oriented());
}

TEST(Topology, BowTieVertexIsNonManifoldWithTwoLoops) {
  MatX3d V(5, 3);
  V << 0, 0, 0, 1, 0.5, 0, 1, -0.5, 0, -1, 0.5, 0, -1, -0.5, 0;
  MatX3i F(2, 3);
  F << 0, 2, 1, 0, 3, 4;
  const TopologyReport r = analyze_topology(V, F);
  ASSERT_EQ(r.nonmanifold_vertices.size(), 1u);
  EXPECT_EQ(r.nonmanifold_vertices[0], 0);
  // Each fan keeps its own loop through the pinch point.
  ASSERT_EQ(r.boundary_loops.size(), 2u);
  for (const auto& l : r.boundary_loops) {
    EXPECT_EQ(l.vertices.size(), 3u);
    EXPECT_TRUE(l.closed);
  }
  EXPECT_EQ(r.components.count, 2);
}

TEST(Topology, PinchedGridsGiveSeparateLoopsDeterministically) {
  // Two grids touching at one corner vertex, sharing the vertex index.
  const TriMesh g = make_grid(1.0, 1.0, 2, 2);
  MatX3d V(2 * g.V.rows() - 1, 3);
  V.topRows(g.V.rows()) = g.V;
  // Second grid placed so its vertex 0 coincides with the first grid's vertex 8 (corner (0.5,0.5)).
  MatX3i F(2 * g.F.rows(), 3);
  F.topRows(g.F.rows()) = g.F;
  for (int v = 1; v < g.num_vertices(); ++v) V.row(g.num_vertices() + v - 1) = g.V.row(v) + Eigen::RowVector3d(1, 1, 0);
  for (int f = 0; f < g.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = g.F(f, k);
      F(g.num_faces() + f, k) = v == 0 ? 8 : g.num_vertices() + v - 1;
    }
  const TopologyReport r = analyze_topology(V, F);
  EXPECT_EQ(r.nonmanifold_vertices, std::vector<int>{8});
  ASSERT_EQ(r.boundary_loops.size(), 2u);
  EXPECT_NEAR(r.boundary_loops[0].perimeter, 4.0, 1e-12);
  EXPECT_NEAR(r.boundary_loops[1].perimeter, 4.0, 1e-12);
  const TopologyReport again = analyze_topology(V, F);
  EXPECT_EQ(again.boundary_loops[0].vertices, r.boundary_loops[0].vertices);
}

TEST(Topology, DefectsAreListed) {
  MatX3d V(6, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 5, 5, 5, 2, 0, 0;
  MatX3i F(3, 3);
  F << 0, 1, 2, 0, 0, 2, 0, 1, 5;  // face 1 repeats an index, face 2 is collinear
  const TopologyReport r = analyze_topology(V, F);
  EXPECT_EQ(r.duplicate_vertices, std::vector<int>{3});
  EXPECT_EQ(r.unreferenced_vertices, (std::vector<int>{3, 4}));
  EXPECT_EQ(r.degenerate_faces, (std::vector<int>{1, 2}));
  EXPECT_EQ(r.num_referenced_vertices, 4);
}

TEST(Topology, BadIndexThrows) {
  MatX3d V(3, 3);
  V.setZero();
  MatX3i F(1, 3);
  F << 0, 1, 3;
  EXPECT_THROW(analyze_topology(V, F), InvalidInputError);
}

}  // namespace
}  // namespace gg
