// Garment measures and resizing; pin groups and the drape driver's stopping rule.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gg/core/errors.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"
#include "gg/sim/cloth_model.h"
#include "gg/sim/drape.h"
#include "gg/sim/resize.h"
#include "sim/sim_test_util.h"

namespace {

TEST(Resize, MeasuresATubeAndReachesTargetMeasures) {
  // Open tube r = 0.15, height 0.6: girth 2 pi r (inscribed 64-gon), length 0.6, width 0.3.
  const gg::TriMesh tube = gg::make_tube(0.15, 0.6, 64, 12);
  const auto m = gg::sim::measure_garment(tube.V, tube.F);
  const double polygon = 64 * 2 * 0.15 * std::sin(std::numbers::pi / 64);
  EXPECT_NEAR(m.chest, polygon, 1e-9);
  EXPECT_NEAR(m.hem, polygon, 1e-9);
  EXPECT_NEAR(m.length, 0.6, 1e-12);
  EXPECT_NEAR(m.width, 0.3, 1e-12);
  const Eigen::Vector3d s =
      gg::sim::scale_for_measures(m, gg::sim::parse_measures("chest=1.1,length=0.5", "--measure"));
  const gg::MatX3d V = gg::sim::scale_about_centre(tube.V, s);
  const auto after = gg::sim::measure_garment(V, tube.F);
  EXPECT_NEAR(after.chest, 1.1, 1e-9);
  EXPECT_NEAR(after.length, 0.5, 1e-12);
  // The centre stays.
  EXPECT_TRUE((0.5 * (V.colwise().minCoeff() + V.colwise().maxCoeff()))
                  .isApprox(0.5 * (tube.V.colwise().minCoeff() + tube.V.colwise().maxCoeff())));
  EXPECT_THROW(gg::sim::parse_measures("chest:1", "--measure"), gg::InvalidInputError);
  EXPECT_THROW(gg::sim::parse_measures("chest=1x", "--measure"), gg::InvalidInputError);
  EXPECT_THROW(gg::sim::scale_for_measures(m, {{"chest", -1.0}}), gg::InvalidInputError);
  EXPECT_THROW(gg::sim::scale_for_measures(m, {{"chest", 1.0}, {"hem", 1.0}}),
               gg::InvalidInputError);
}

TEST(Resize, ResizedMeshIsItsOwnRestShape) {
  // Non-uniform scaling changes dihedral angles; the model of the resized mesh measures them on
  // the resized geometry, so the resized garment starts at rest.
  const gg::TriMesh shirt = gg::make_tshirt_mesh({.edge_length = 0.05});
  const gg::MatX3d V = gg::sim::scale_about_centre(shirt.V, Eigen::Vector3d(1.2, 0.9, 1.2));
  const auto before = gg::sim::build_cloth_model(shirt.V, shirt.F, 0.15, false);
  const auto after = gg::sim::build_cloth_model(V, shirt.F, 0.15, false);
  EXPECT_GT((before.rest_angle - after.rest_angle).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(before.H, after.H);
}

TEST(PinGroups, WaistbandIsTheTopOpeningsRim) {
  const gg::TriMesh skirt = gg::make_skirt_mesh({.edge_length = 0.05});
  const auto waist = gg::sim::pin_group(skirt.V, skirt.F, "waistband");
  ASSERT_FALSE(waist.empty());
  const double top = skirt.V.col(1).maxCoeff();
  for (int v : waist) EXPECT_GT(skirt.V(v, 1), top - 0.02);
  EXPECT_EQ(gg::sim::pin_group(skirt.V, skirt.F, "top-rim"), waist);
  EXPECT_TRUE(gg::sim::pin_group(skirt.V, skirt.F, "none").empty());
  EXPECT_THROW(gg::sim::pin_group(skirt.V, skirt.F, "elbows"), gg::InvalidInputError);
}

TEST(Drape, StopsWhenStaticAndRecordsFrames) {
  // A sheet lying on a wide box settles at once.
  const gg::TriMesh box = gg::sim::test::box_mesh(Eigen::Vector3d(-1, -0.1, -1), Eigen::Vector3d(1, 0, 1));
  const gg::TriMesh sheet = gg::sim::test::horizontal_sheet(0.4, 8, 0.01);
  gg::sim::DrapeOptions o;
  o.frames = 200;
  o.until_static = true;
  o.cloth.sdf_cell = 0.02;
  const auto r = gg::sim::drape(sheet.V, sheet.F, box.V, box.F, {}, o);
  EXPECT_TRUE(r.reached_static);
  EXPECT_LT(static_cast<int>(r.stats.size()), 200);
  EXPECT_EQ(r.static_frame, static_cast<int>(r.stats.size()));
  EXPECT_EQ(r.recorded_frame.back(), r.static_frame);
  EXPECT_NEAR(r.positions.col(1).mean(), o.cloth.thickness, 0.002);
  o.until_static = false;
  o.frames = 30;
  o.max_recorded_frames = 10;
  const auto all = gg::sim::drape(sheet.V, sheet.F, box.V, box.F, {}, o);
  EXPECT_EQ(all.stats.size(), 30u);
  EXPECT_EQ(all.recorded.size(), 10u);
  EXPECT_EQ(all.recorded_frame.back(), 30);
}

}  // namespace
