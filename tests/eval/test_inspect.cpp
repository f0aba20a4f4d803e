#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gg/eval/inspect.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"

namespace gg {
namespace {

TEST(Inspect, TubeSplitAtItsSeamIsWeldedBeforeAnalysis) {
  const int n = 12;
  const TriMesh t = make_tube(0.5, 1.0, n, 3);
  TriMesh m;  // positions duplicated along the UV seam, as exporters write them
  m.V.resize((n + 1) * 4, 3);
  for (int j = 0; j <= 3; ++j)
    for (int i = 0; i <= n; ++i) m.V.row(j * (n + 1) + i) = t.V.row(j * n + (i % n));
  m.F = t.FUV;
  m.UV = t.UV;
  m.FUV = t.FUV;
  const nlohmann::json r = inspect_mesh(m);
  EXPECT_EQ(r["vertices"], 52);
  EXPECT_EQ(r["faces"], 2 * n * 3);
  EXPECT_EQ(r["uvs"], 52);
  EXPECT_EQ(r["welded"], 4);
  EXPECT_EQ(r["duplicate_vertices"], 4);
  EXPECT_EQ(r["components"], 1);
  EXPECT_EQ(r["euler_characteristic"], 0);
  ASSERT_EQ(r["boundary_loops"]["count"], 2);
  const double perim = 2.0 * n * 0.5 * std::sin(std::numbers::pi / n);
  for (const auto& l : r["boundary_loops"]["loops"]) {
    EXPECT_EQ(l["vertices"], n);
    EXPECT_NEAR(l["perimeter"].get<double>(), perim, 1e-12);
    EXPECT_NEAR(l["area"].get<double>(), 0.5 * n * 0.25 * std::sin(2 * std::numbers::pi / n), 1e-12);
  }
  EXPECT_EQ(r["self_intersections"], 0);
  EXPECT_EQ(r["nonmanifold_edges"], 0);
  EXPECT_EQ(r["folded_edges"], 0);
  EXPECT_NEAR(r["bbox"]["min"][1].get<double>(), -0.5, 1e-12);
  EXPECT_NEAR(r["bbox"]["max"][1].get<double>(), 0.5, 1e-12);
}

TEST(Inspect, GridNumbersAndText) {
  const TriMesh g = make_grid(1.0, 1.0, 4, 4);
  const nlohmann::json r = inspect_mesh(g);
  EXPECT_NEAR(r["min_angle_deg"].get<double>(), 45.0, 1e-9);
  EXPECT_NEAR(r["angle_p01_deg"].get<double>(), 45.0, 1e-9);
  EXPECT_NEAR(r["angle_median_deg"].get<double>(), 45.0, 1e-9);
  EXPECT_NEAR(r["area_ratio"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(r["welded"], 0);
  for (const char* key :
       {"vertices", "faces", "uvs", "components", "boundary_loops", "nonmanifold_edges",
        "nonmanifold_vertices", "duplicate_vertices", "unreferenced_vertices", "degenerate_faces",
        "self_intersections", "euler_characteristic", "min_angle_deg", "angle_p01_deg",
        "angle_median_deg", "aspect_min", "aspect_p01", "edge_cv", "area_ratio", "folded_edges",
        "folded_edge_fraction", "bbox", "welded"}) {
    EXPECT_TRUE(r.contains(key)) << key;
  }
  const std::string text = format_inspect(r);
  EXPECT_NE(text.find("openings              1"), std::string::npos) << text;
  EXPECT_NE(text.find("perimeter 4"), std::string::npos) << text;
}

TEST(Inspect, TshirtHasFourOpeningsHemFirst) {
  GarmentShapeOptions o;
  o.edge_length = 0.03;
  const nlohmann::json r = inspect_mesh(make_tshirt_mesh(o));
  ASSERT_EQ(r["boundary_loops"]["count"], 4);
  const auto& loops = r["boundary_loops"]["loops"];
  for (int i = 1; i < 4; ++i)
    EXPECT_GE(loops[i - 1]["perimeter"].get<double>(), loops[i]["perimeter"].get<double>());
  EXPECT_EQ(r["components"], 1);
  EXPECT_EQ(r["self_intersections"], 0);
  EXPECT_GE(r["angle_p01_deg"].get<double>(), 25.0);
}

TEST(Inspect, DefectsAreCounted) {
  TriMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 7, 7, 7, 2, 0, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 1, 5;
  const nlohmann::json r = inspect_mesh(m);
  EXPECT_EQ(r["duplicate_vertices"], 1);
  EXPECT_EQ(r["unreferenced_vertices"], 2);
  EXPECT_EQ(r["degenerate_faces"], 1);
}

}  // namespace
}  // namespace gg
