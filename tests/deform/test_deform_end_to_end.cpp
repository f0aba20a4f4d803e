// End to end: a small open tube deformed toward a bulged closed target keeps its openings and
// gets closer to the target.
#include <gtest/gtest.h>

#include "gg/core/log.h"
#include "gg/geometry/align.h"
#include "gg/deform/deform.h"
#include "gg/eval/compare.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/quality.h"

namespace {

gg::TriMesh barrel_target() {
  // Wider in the middle than the tube, closed at both ends.
  return gg::make_loft({{-0.5, 0.30, 0.30}, {-0.25, 0.45, 0.40}, {0.0, 0.55, 0.45},
                        {0.25, 0.45, 0.40}, {0.5, 0.30, 0.30}},
                       32, 4);
}

gg::DeformConfig small_config() {
  gg::DeformConfig c;
  c.iterations = 250;
  c.cd_decay_start = 150;
  c.mesh_samples = 1500;
  c.guide_samples = 1500;
  c.views = 2;
  c.view_size = 64;
  c.learning_rate = 5e-3;
  return c;
}

}  // namespace

TEST(DeformEndToEnd, TubeTowardBarrelKeepsOpeningsAndGetsCloser) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 24, 12);
  const gg::TriMesh target = barrel_target();
  const gg::DeformResult r = gg::deform_to_guide(tube, target, small_config());
  ASSERT_TRUE(r.V.allFinite());
  EXPECT_EQ(r.iterations_run, 250);
  EXPECT_EQ(r.num_openings, 2);

  // Distances in the target's frame: the result is written there.
  const gg::Similarity tf = gg::unit_box_frame(tube.V), gf = gg::unit_box_frame(target.V);
  const gg::MatX3d before = gf.from_frame(tf.to_frame(tube.V));
  const double d_before = gg::chamfer_distance(before, tube.F, target.V, target.F, 4000, 3).mean;
  const double d_after = gg::chamfer_distance(r.V, tube.F, target.V, target.F, 4000, 3).mean;
  EXPECT_LT(d_after, 0.6 * d_before) << "before " << d_before << " after " << d_after;

  // Openings: still two loops, and neither closed to a slit.
  const auto loops0 = gg::boundary_loops(tube.V, tube.F);
  const auto loops1 = gg::boundary_loops(r.V, tube.F);
  ASSERT_EQ(loops1.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const double r0 = loops0[k].area / (loops0[k].perimeter * loops0[k].perimeter);
    const double r1 = loops1[k].area / (loops1[k].perimeter * loops1[k].perimeter);
    EXPECT_GT(r1 / r0, 0.7) << "opening " << k;
  }
  const gg::QualityReport q = gg::analyze_quality(r.V, tube.F);
  EXPECT_GT(q.min_angle.p01, 15.0);
  EXPECT_EQ(q.folded_edges, 0);
}

TEST(DeformEndToEnd, ZeroIterationsReproducesTemplateInGuideFrame) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 12, 4);
  gg::TriMesh target = barrel_target();
  target.V *= 3.0;  // the result must come out in the guide's units
  gg::DeformConfig c = small_config();
  c.iterations = 0;
  const gg::DeformResult r = gg::deform_to_guide(tube, target, c);
  const gg::MatX3d expected =
      gg::unit_box_frame(target.V).from_frame(gg::unit_box_frame(tube.V).to_frame(tube.V));
  EXPECT_LT((r.V - expected).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(DeformEndToEnd, SplitSeamsAndSeveralPiecesKeepLayout) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  // Two tubes in one template, one of them with its seam vertices duplicated.
  gg::TriMesh a = gg::make_tube(0.2, 0.8, 12, 4);
  gg::TriMesh m = a;
  const int n = a.num_vertices();
  m.V.conservativeResize(2 * n + 1, 3);
  m.V.middleRows(n, n) = a.V;
  m.V.middleRows(n, n).col(0).array() += 0.6;
  m.V.row(2 * n) = a.V.row(0).array() + 0.6;  // a duplicate of vertex n (after the shift)
  m.V(2 * n, 1) = a.V(0, 1);
  m.V(2 * n, 2) = a.V(0, 2);
  m.F.conservativeResize(2 * a.num_faces(), 3);
  m.F.bottomRows(a.num_faces()) = a.F.array() + n;
  // Faces of the second tube that used vertex n now use its duplicate instead.
  for (Eigen::Index f = a.num_faces(); f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) == n && f % 2 == 0) m.F(f, k) = 2 * n;
  m.UV.resize(0, 2);
  m.FUV.resize(0, 3);
  gg::DeformConfig c = small_config();
  c.iterations = 40;
  const gg::DeformResult r = gg::deform_to_guide(m, barrel_target(), c);
  EXPECT_EQ(r.V.rows(), m.V.rows());
  EXPECT_EQ(r.num_components, 2);
  EXPECT_LT((r.V.row(2 * n) - r.V.row(n)).norm(), 1e-12) << "welded duplicates move together";
  EXPECT_FALSE(r.preparation.empty());
}

TEST(DeformSchedule, ChamferWeightDecaysAfterStart) {
  gg::DeformConfig c;
  c.iterations = 1000;
  c.cd_decay_start = 500;
  c.cd_decay_final = 0.25;
  EXPECT_DOUBLE_EQ(gg::chamfer_schedule(c, 0), 1.0);
  EXPECT_DOUBLE_EQ(gg::chamfer_schedule(c, 499), 1.0);
  EXPECT_NEAR(gg::chamfer_schedule(c, 999), 0.25, 1e-12);
  EXPECT_GT(gg::chamfer_schedule(c, 700), gg::chamfer_schedule(c, 800));
}

TEST(DeformRobustness, NonFiniteStepsRollBackAndStopWithAReason) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 12, 4);
  gg::DeformConfig c = small_config();
  c.iterations = 30;
  c.learning_rate = 1e300;  // the first step overflows every loss
  c.max_rollbacks = 3;
  const gg::DeformResult r = gg::deform_to_guide(tube, barrel_target(), c);
  EXPECT_EQ(r.rollbacks, 3);
  EXPECT_NE(r.stop_reason.find("non-finite"), std::string::npos) << r.stop_reason;
  ASSERT_TRUE(r.V.allFinite());
  // The best iterate is the undeformed template (in the guide's frame).
  const gg::TriMesh target = barrel_target();
  const gg::MatX3d expected =
      gg::unit_box_frame(target.V).from_frame(gg::unit_box_frame(tube.V).to_frame(tube.V));
  EXPECT_LT((r.V - expected).cwiseAbs().maxCoeff(), 1e-9);
}
