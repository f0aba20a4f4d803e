#include <gtest/gtest.h>

#include "gg/mesh/clean.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/topology.h"
#include "gg/mesh/weld.h"

namespace gg {
namespace {

// A tube whose seam column of vertices is stored twice (as exporters do at UV seams).
TriMesh split_tube(int segments, int rings) {
  const TriMesh t = make_tube(0.5, 1.0, segments, rings);
  TriMesh m;
  const int cols = segments + 1;
  m.V.resize(cols * (rings + 1), 3);
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i <= segments; ++i)
      m.V.row(j * cols + i) = t.V.row(j * segments + (i % segments));
  m.F = t.FUV;  // the UV index buffer has exactly the split layout
  m.UV = t.UV;
  m.FUV = t.FUV;
  return m;
}

TEST(Weld, SplitTubeRecoversTubeTopology) {
  const TriMesh m = split_tube(16, 4);
  const TopologyReport before = analyze_topology(m.V, m.F);
  // Unwelded, the tube is a rectangle: one loop around its four sides.
  EXPECT_EQ(before.boundary_loops.size(), 1u);
  EXPECT_EQ(before.euler_characteristic, 1);
  EXPECT_EQ(before.duplicate_vertices.size(), 5u);
  const WeldResult w = weld_positions(m.V, m.F, 1e-7);
  EXPECT_EQ(w.num_merged, 5);
  EXPECT_EQ(w.V.rows(), 16 * 5);
  const TopologyReport after = analyze_topology(w.V, w.F);
  EXPECT_EQ(after.boundary_loops.size(), 2u);
  EXPECT_EQ(after.euler_characteristic, 0);
  EXPECT_TRUE(after.is_manifold());
  // The map sends both copies of a seam vertex to one welded vertex, the others keep their order.
  EXPECT_EQ(w.map(0), w.map(16));
  EXPECT_EQ(w.map(1), 1);
  for (int v = 0; v < m.num_vertices(); ++v) EXPECT_EQ(w.V.row(w.map(v)), m.V.row(v));
}

TEST(Weld, ToleranceIsRelativeToTheBoundingBox) {
  MatX3d V(4, 3);
  V << 0, 0, 0, 1000, 0, 0, 1000 + 1e-5, 0, 0, 0, 1000, 0;
  MatX3i F(1, 3);
  F << 0, 1, 3;
  EXPECT_EQ(weld_positions(V, F, 1e-9).num_merged, 0);  // 1e-5 > 1e-9 * 1414
  EXPECT_EQ(weld_positions(V, F, 1e-8).num_merged, 1);  // 1e-5 < 1e-8 * 1414
  EXPECT_EQ(weld_positions(V, F, 0.0).num_merged, 0);
}

TEST(Weld, ExactModeMergesOnlyIdenticalPositions) {
  MatX3d V(3, 3);
  V << 0.1, 0.2, 0.3, 0.1, 0.2, 0.3, 0.1, 0.2, 0.30000001;
  MatX3i F(1, 3);
  F << 0, 1, 2;
  const WeldResult w = weld_positions(V, F, 0.0);
  EXPECT_EQ(w.num_merged, 1);
  EXPECT_EQ(w.F(0, 1), w.F(0, 0));
}

TEST(Clean, RemovesDuplicatesDegenerateAndUnreferenced) {
  TriMesh m;
  m.V.resize(7, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 1, 0, 0, 9, 9, 9, 2, 0, 0;
  m.F.resize(4, 3);
  m.F << 0, 1, 2,  //
      4, 3, 2,     // uses the duplicate of vertex 1
      0, 0, 2,     // repeated index
      0, 1, 6;     // collinear
  m.face_group = Eigen::Vector4i(0, 1, 2, 3);
  m.group_names = {"a", "b", "c", "d"};
  const CleanResult r = clean_mesh(m);
  EXPECT_EQ(r.merged_vertices, 1);
  EXPECT_EQ(r.removed_degenerate_faces, 2);
  EXPECT_EQ(r.removed_unreferenced_vertices, 2);  // vertex 5 and vertex 6 (only in a removed face)
  ASSERT_EQ(r.mesh.num_faces(), 2);
  EXPECT_EQ(r.mesh.num_vertices(), 4);
  EXPECT_EQ(r.kept_faces, Eigen::Vector2i(0, 1));
  EXPECT_EQ(r.vertex_map(4), r.vertex_map(1));
  EXPECT_EQ(r.vertex_map(5), -1);
  EXPECT_EQ(r.vertex_map(6), -1);
  EXPECT_EQ(r.mesh.F(1, 0), r.vertex_map(1));
  EXPECT_EQ(r.mesh.face_group(1), 1);
  ASSERT_EQ(r.actions.size(), 3u);
  EXPECT_EQ(r.actions[0], "merged 1 duplicate vertices");
  EXPECT_EQ(r.actions[1], "removed 2 degenerate faces");
  EXPECT_EQ(r.actions[2], "removed 2 unreferenced vertices");
  const TopologyReport t = analyze_topology(r.mesh.V, r.mesh.F);
  EXPECT_TRUE(t.duplicate_vertices.empty());
  EXPECT_TRUE(t.degenerate_faces.empty());
  EXPECT_TRUE(t.unreferenced_vertices.empty());
  // Every kept vertex maps back to an original at the same position.
  for (int v = 0; v < m.num_vertices(); ++v)
    if (r.vertex_map(v) >= 0) {
      EXPECT_EQ(r.mesh.V.row(r.vertex_map(v)), m.V.row(v));
    }
}

TEST(Clean, CleanMeshIsUntouched) {
  const TriMesh m = make_icosphere(1.0, 2);
  const CleanResult r = clean_mesh(m);
  EXPECT_TRUE(r.actions.empty());
  EXPECT_EQ(r.mesh.V, m.V);
  EXPECT_EQ(r.mesh.F, m.F);
}

TEST(Clean, SplitTubeWithUvsKeepsUvIndices) {
  const TriMesh m = [] {
    TriMesh t = make_tube(0.5, 1.0, 8, 2);
    TriMesh s;
    s.V.resize(9 * 3, 3);
    for (int j = 0; j <= 2; ++j)
      for (int i = 0; i <= 8; ++i) s.V.row(j * 9 + i) = t.V.row(j * 8 + (i % 8));
    s.F = t.FUV;
    s.UV = t.UV;
    s.FUV = t.FUV;
    return s;
  }();
  const CleanResult r = clean_mesh(m);
  EXPECT_EQ(r.merged_vertices, 3);
  EXPECT_EQ(r.mesh.num_vertices(), 24);
  EXPECT_EQ(r.mesh.FUV, m.FUV);
  EXPECT_EQ(r.mesh.UV, m.UV);
  EXPECT_EQ(analyze_topology(r.mesh.V, r.mesh.F).boundary_loops.size(), 2u);
}

}  // namespace
}  // namespace gg
