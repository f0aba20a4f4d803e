// Garment measures and resizing; pin groups and the drape driver's stopping rule.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gg/core/errors.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"
#include "gg/sim/body_sdf.h"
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

namespace {

// A flat tube (an elliptic section 0.52 m wide and 0.06 m deep, 1.09 m round) through the middle
// of an ellipsoid "torso" 0.34 m wide and 0.24 m deep (0.92 m round): a garment as flat as the
// procedural templates on a body twice as deep. Its perimeter has room for the body, but most of
// it starts inside. No gravity, so what is measured is the way out of the body.
struct FlatTubeOnTorso {
  gg::TriMesh body, tube;
  FlatTubeOnTorso() {
    body = gg::make_icosphere(1.0, 3);
    for (int i = 0; i < body.V.rows(); ++i) body.V.row(i) = body.V.row(i).cwiseProduct(Eigen::RowVector3d(0.17, 0.30, 0.12));
    tube = gg::make_tube(1.0, 0.24, 64, 12);
    for (int i = 0; i < tube.V.rows(); ++i) tube.V.row(i) = tube.V.row(i).cwiseProduct(Eigen::RowVector3d(0.26, 1.0, 0.03));
  }
};

gg::sim::DrapeResult drape_flat_tube(bool dressing) {
  const FlatTubeOnTorso s;
  gg::sim::DrapeOptions o;
  o.frames = 48;
  o.cloth.gravity.setZero();
  o.cloth.sdf_cell = 0.01;
  o.dressing.enabled = dressing;
  return gg::sim::drape(s.tube.V, s.tube.F, s.body.V, s.body.F, {}, o);
}

TEST(Drape, DressingGrowsTheBodyUnderAFlatGarment) {
  const FlatTubeOnTorso s;
  const gg::sim::DrapeResult r = drape_flat_tube(true);
  EXPECT_GT(r.initially_inside, s.tube.V.rows() / 3);
  // The starting inset: the deepest vertex (the middle of the front and back, 9 cm deep) plus the
  // thickness.
  EXPECT_NEAR(r.dressing_inset, 0.12 - 0.03 + 0.004, 0.01);
  EXPECT_EQ(r.dressing_frames, 24);
  ASSERT_TRUE(r.positions.allFinite());
  const gg::sim::FrameStats& last = r.stats.back();
  EXPECT_EQ(last.penetrating, 0);
  EXPECT_LT(last.mean_strain, 0.03);
  EXPECT_LE(last.max_strain, 0.15);
  // Front stays in front and back behind (the body grew between them), and the tube rests on the
  // body: its middle band touches it.
  double closest = 1e9;
  for (int i = 0; i < r.positions.rows(); ++i) {
    if (std::abs(s.tube.V(i, 0)) < 0.08) {
      EXPECT_GT(r.positions(i, 2) * s.tube.V(i, 2), 0) << "vertex " << i << " went through the body";
      EXPECT_GT(std::abs(r.positions(i, 2)), 0.12);
    }
    if (std::abs(s.tube.V(i, 1)) < 0.03) {
      closest = std::min(closest, gg::sim::signed_distance_brute_force(s.body.V, s.body.F, r.positions.row(i).transpose()));
    }
  }
  EXPECT_LT(closest, 0.01);
  // A garment outside the body needs no dressing.
  gg::sim::DrapeOptions o;
  o.frames = 2;
  gg::TriMesh loose = s.tube;
  loose.V.col(2) *= 0.2 / 0.03;
  const auto outside = gg::sim::drape(loose.V, loose.F, s.body.V, s.body.F, {}, o);
  EXPECT_EQ(outside.initially_inside, 0);
  EXPECT_EQ(outside.dressing_inset, 0.0);
  EXPECT_EQ(outside.dressing_frames, 0);
}

TEST(ClothSolver, BodyInsetErodesTheColliderAndGrowsBackOverAStep) {
  // A sheet 1 cm inside a wide box's top falls onto the box eroded by 2 cm, then is lifted out
  // when the inset returns to 0 over one step; statistics measure against the true box.
  const gg::TriMesh box = gg::sim::test::box_mesh(Eigen::Vector3d(-1, -0.3, -1), Eigen::Vector3d(1, 0, 1));
  const gg::TriMesh sheet = gg::sim::test::horizontal_sheet(0.3, 6, -0.01);
  gg::sim::ClothParams p;
  p.sdf_cell = 0.01;
  p.self_collision = false;
  gg::sim::ClothSolver solver(sheet.V, sheet.F, p);
  solver.set_body(box.V, box.F);
  solver.set_body_inset(0.02);
  EXPECT_EQ(solver.body_inset(), 0.02);
  EXPECT_NEAR(solver.body_distance(Eigen::Vector3d(0, -0.01, 0)), -0.01, 1e-3);  // the true box
  for (int f = 0; f < 24; ++f) solver.step(1.0 / 24);
  EXPECT_NEAR(solver.positions().col(1).mean(), -0.02 + p.thickness, 0.002);
  EXPECT_EQ(solver.measure().penetrating, sheet.V.rows());
  solver.set_body_inset_target(0);
  solver.step(1.0 / 24);
  EXPECT_EQ(solver.body_inset(), 0.0);
  for (int f = 0; f < 6; ++f) solver.step(1.0 / 24);
  EXPECT_NEAR(solver.positions().col(1).mean(), p.thickness, 0.002);
  EXPECT_EQ(solver.measure().penetrating, 0);
  EXPECT_LT(solver.measure().max_strain, 0.02);
  EXPECT_THROW(solver.set_body_inset(-0.01), gg::InvalidInputError);
}

}  // namespace
