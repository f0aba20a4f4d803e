// `compare`'s numbers on cases with known answers: the Chamfer distance of parallel sheets, a
// garment compared with itself, a garment with one opening pinched shut, and the text summary.
#include <gtest/gtest.h>

#include "gg/eval/compare.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"

namespace {

gg::TriMesh tshirt() {
  gg::GarmentShapeOptions o;
  o.edge_length = 0.04;
  return gg::make_tshirt_mesh(o);
}

}  // namespace

TEST(ChamferDistance, ParallelSheetsAreTheirGapApart) {
  const gg::TriMesh a = gg::make_grid(1.0, 1.0, 20, 20);
  gg::TriMesh b = a;
  const double gap = 0.1;
  b.V.col(2).array() += gap;
  const gg::ChamferDistance c = gg::chamfer_distance(a.V, a.F, b.V, b.F, 20000, 3);
  // Nearest samples are at least the gap apart and, with 20K samples on a unit square (spacing
  // ~0.007), hardly more.
  EXPECT_GE(c.mean, gap);
  EXPECT_LT(c.mean, gap * 1.02);
  EXPECT_NEAR(c.squared, 2 * gap * gap, 0.05 * 2 * gap * gap);

  const gg::ChamferDistance self = gg::chamfer_distance(a.V, a.F, a.V, a.F, 20000, 3);
  EXPECT_LT(self.mean, 0.01);  // only the sampling noise of two independent sample sets
  EXPECT_GT(self.mean, 0.0);
}

TEST(ChamferDistance, IsSymmetricInItsArguments) {
  const gg::TriMesh a = gg::make_icosphere(1.0, 3);
  gg::TriMesh b = a;
  b.V.col(0) *= 1.5;  // an ellipsoid: A inside B, distances differ per direction
  const gg::ChamferDistance ab = gg::chamfer_distance(a.V, a.F, b.V, b.F, 5000, 11);
  const gg::ChamferDistance ba = gg::chamfer_distance(b.V, b.F, a.V, a.F, 5000, 11);
  EXPECT_NEAR(ab.mean, ba.mean, 0.05 * ab.mean);
  EXPECT_GT(ab.mean, 0.05);
}

TEST(CompareGarments, AGarmentMatchesItselfAndPasses) {
  const gg::TriMesh t = tshirt();
  gg::CompareOptions o;
  o.samples = 4000;
  o.silhouette_size = 128;
  const nlohmann::json r = gg::compare_garments(t, t, t, std::nullopt, o);
  EXPECT_GT(r["iou"].get<double>(), 0.99);
  EXPECT_EQ(r["real_openings"].get<int>(), 4);
  EXPECT_EQ(r["result_openings"].get<int>(), 4);
  EXPECT_NEAR(r["min_opening_ratio"].get<double>(), 1.0, 1e-9);
  for (const auto& e : r["openings"]) EXPECT_NEAR(e["centre_distance"].get<double>(), 0.0, 1e-9);
  // The template reference sets the Chamfer bound at a quarter of its own distance.
  EXPECT_NEAR(r["chamfer"]["bound"].get<double>(), 0.25 * r["chamfer"]["template"]["mean"].get<double>(),
              1e-12);
  EXPECT_TRUE(r["checks"]["openings_area_ge_0.3"].get<bool>());
  EXPECT_TRUE(r["checks"]["iou_ge_0.88"].get<bool>());
  EXPECT_TRUE(r["checks"]["angle_p01_ge_15"].get<bool>());
  // Result and template are the same mesh, so both Chamfer distances are sampling noise alone
  // (the same seed) and the bound check holds only as an equality case: it is not asserted.
  EXPECT_FALSE(r.contains("guide_multiview_iou"));
}

TEST(CompareGarments, APinchedOpeningAndAShiftedSilhouetteFail) {
  const gg::TriMesh real = tshirt();
  gg::TriMesh result = real;
  // Pinch the smallest opening (a sleeve or the neck) to a tenth of its size.
  std::vector<gg::BoundaryLoop> loops = gg::boundary_loops(result.V, result.F);
  ASSERT_EQ(loops.size(), 4u);
  const gg::BoundaryLoop& small = *std::min_element(
      loops.begin(), loops.end(), [](const auto& a, const auto& b) { return a.area < b.area; });
  Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
  for (int v : small.vertices) c += result.V.row(v);
  c /= double(small.vertices.size());
  for (int v : small.vertices) result.V.row(v) = c + 0.3 * (result.V.row(v) - c);

  gg::CompareOptions o;
  o.samples = 4000;
  o.silhouette_size = 128;
  const nlohmann::json r = gg::compare_garments(result, real, std::nullopt, std::nullopt, o);
  EXPECT_LT(r["min_opening_ratio"].get<double>(), 0.3 * 0.3 * 1.2);  // area scales with 0.3^2
  EXPECT_FALSE(r["checks"]["openings_area_ge_0.3"].get<bool>());
  EXPECT_FALSE(r["pass"].get<bool>());
  EXPECT_FALSE(r["chamfer"].contains("bound"));  // no reference given: no Chamfer check
  const std::string text = gg::format_compare(r);
  EXPECT_NE(text.find("[FAIL] openings_area_ge_0.3"), std::string::npos);
  EXPECT_EQ(text.substr(text.size() - 5), "FAIL\n");

  // A sheared result covers a different front silhouette.
  gg::TriMesh sheared = real;
  sheared.V.col(0) += 0.8 * sheared.V.col(1);
  const nlohmann::json s = gg::compare_garments(sheared, real, std::nullopt, std::nullopt, o);
  EXPECT_LT(s["iou"].get<double>(), 0.88);
  EXPECT_FALSE(s["checks"]["iou_ge_0.88"].get<bool>());
}

TEST(CompareGarments, AGuideAddsItsMultiviewIouAndBound) {
  const gg::TriMesh t = tshirt();
  gg::TriMesh guide = t;
  guide.V.col(2) *= 1.3;
  gg::CompareOptions o;
  o.samples = 3000;
  o.silhouette_size = 96;
  const nlohmann::json r = gg::compare_garments(t, t, std::nullopt, guide, o);
  ASSERT_TRUE(r.contains("guide_multiview_iou"));
  EXPECT_LT(r["guide_multiview_iou"].get<double>(), 1.0);
  EXPECT_GT(r["guide_multiview_iou"].get<double>(), 0.5);
  EXPECT_NEAR(r["chamfer"]["bound"].get<double>(), 4.0 * r["chamfer"]["guide"]["mean"].get<double>(),
              1e-12);
  EXPECT_NE(gg::format_compare(r).find("silhouette IoU vs guide"), std::string::npos);
}
