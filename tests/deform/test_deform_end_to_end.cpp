// End to end: a small open tube deformed toward a bulged closed target keeps its openings and
// gets closer to the target.
#include <gtest/gtest.h>

#include "gg/core/errors.h"

#include <limits>
#include <memory>

#include "gg/core/log.h"
#include "gg/geometry/align.h"
#include "gg/deform/deform.h"
#include "gg/deform/losses/laplacian_loss.h"
#include "gg/deform/losses/opening_loss.h"
#include "gg/deform/losses/repulsion_loss.h"
#include "gg/deform/losses/triangle_loss.h"
#include "gg/eval/compare.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/quality.h"
#include "deform/test_loss_common.h"

namespace {

gg::TriMesh barrel_target() { return gg::test::barrel_guide(); }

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

// Every regulariser does its job: a tube pulled toward a flat, wide closed guide (its front and
// back walls are pulled together, its openings toward the guide's caps) ends with a larger value
// of each regulariser's own energy when that regulariser alone is switched off. A deformation
// that ignored any one weight (or a term left out of the objective) fails here.
TEST(DeformEndToEnd, EachRegulariserImprovesItsOwnMeasure) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 16, 8);
  const gg::TriMesh flat = gg::make_loft(
      {{-0.5, 0.40, 0.05}, {-0.2, 0.55, 0.06}, {0.2, 0.55, 0.06}, {0.5, 0.40, 0.05}}, 24, 3);
  gg::DeformConfig c = small_config();
  c.iterations = 120;
  c.cd_decay_start = 80;
  c.mesh_samples = 800;
  c.guide_samples = 800;
  c.weights["2d"] = 0.0;
  // Measures in the shared frame of the template (where the losses live).
  const gg::Similarity tf = gg::unit_box_frame(tube.V), gf = gg::unit_box_frame(flat.V);
  const gg::MatX3d V0 = tf.to_frame(tube.V);
  auto in_frame = [&](const gg::MatX3d& Vg) { return gf.to_frame(Vg); };
  gg::LaplacianLoss lap(V0, tube.F);
  gg::TriangleLoss triag(V0, tube.F);
  gg::OpeningLoss open(V0, gg::test::tube_loops(16, 8));
  gg::RepulsionLoss repel(V0, tube.F);
  auto measure = [&](const std::string& name, const gg::MatX3d& V) {
    if (name == "lap") return lap.evaluate(V, nullptr);
    if (name == "triag") return triag.evaluate(V, nullptr).total();
    if (name == "open") return open.evaluate(V, nullptr);
    return repel.evaluate(V, nullptr);
  };
  const gg::MatX3d all = in_frame(gg::deform_to_guide(tube, flat, c).V);
  for (const std::string name : {"lap", "triag", "open", "repel"}) {
    gg::DeformConfig without = c;
    without.weights[name] = 0.0;
    const gg::MatX3d V = in_frame(gg::deform_to_guide(tube, flat, without).V);
    const double with_it = measure(name, all), without_it = measure(name, V);
    EXPECT_GT(without_it, 1.1 * with_it + 1e-12) << name << ": with " << with_it << ", without " << without_it;
  }
}

namespace {

// A term that returns a NaN gradient at chosen iterations (and nothing otherwise), to drive the
// optimiser's rollback through the gradient path rather than through the positions.
class NanGradientTerm : public gg::LossTerm {
 public:
  NanGradientTerm(int from, int count) : LossTerm("embed", gg::LossDomain::kPositions), from_(from), count_(count) {}
  double value_and_gradient(const gg::LossState& s, gg::MatX3d* grad, gg::LossLog& log) override {
    const bool poison = s.iteration >= from_ && calls_ < count_;
    if (poison) ++calls_;
    if (grad) {
      grad->setZero(s.V.rows(), 3);
      if (poison) (*grad)(0, 0) = std::numeric_limits<double>::quiet_NaN();
    }
    log["embed"] = 0.0;
    return 0.0;
  }

 private:
  int from_, count_, calls_ = 0;
};

}  // namespace

TEST(DeformRobustness, NanGradientRollsBackToTheBestIterateWithASmallerStep) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 12, 4);
  gg::DeformConfig c = small_config();
  c.iterations = 30;
  c.weights["2d"] = 0.0;
  c.weights["embed"] = 1.0;
  const auto extra = [](const gg::TermContext&) {
    std::vector<std::unique_ptr<gg::LossTerm>> terms;
    terms.push_back(std::make_unique<NanGradientTerm>(10, 2));
    return terms;
  };
  const gg::DeformResult r = gg::deform_to_guide(tube, barrel_target(), c, {}, {}, extra);
  EXPECT_EQ(r.rollbacks, 2);
  EXPECT_EQ(r.iterations_run, 30);
  EXPECT_NE(r.stop_reason.find("completed"), std::string::npos) << r.stop_reason;
  ASSERT_TRUE(r.V.allFinite());
  // The two poisoned iterations are not in the history, and the step was halved twice.
  ASSERT_EQ(r.history.size(), 28u);
  EXPECT_NEAR(r.history.back().learning_rate, 0.25 * c.learning_rate, 1e-15);
  EXPECT_NEAR(r.history.front().learning_rate, c.learning_rate, 1e-15);

  // A gradient that stays NaN uses up the rollbacks and stops with a reason.
  gg::DeformConfig c2 = c;
  c2.max_rollbacks = 3;
  const auto always = [](const gg::TermContext&) {
    std::vector<std::unique_ptr<gg::LossTerm>> terms;
    terms.push_back(std::make_unique<NanGradientTerm>(0, 1000));
    return terms;
  };
  const gg::DeformResult r2 = gg::deform_to_guide(tube, barrel_target(), c2, {}, {}, always);
  EXPECT_EQ(r2.rollbacks, 3);
  EXPECT_NE(r2.stop_reason.find("non-finite"), std::string::npos) << r2.stop_reason;
  EXPECT_TRUE(r2.history.empty());
  ASSERT_TRUE(r2.V.allFinite());
}

// A positive 'embed' weight needs a term that reads it (the image-embedding loss of gg/models):
// without one the run is refused instead of ignoring the weight.
TEST(DeformRobustness, EmbedWeightWithoutAnEmbeddingTermIsRefused) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 12, 4);
  gg::DeformConfig c = small_config();
  c.iterations = 2;
  c.weights["embed"] = 4.0;
  try {
    gg::deform_to_guide(tube, barrel_target(), c);
    FAIL() << "expected InvalidInputError";
  } catch (const gg::InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("no image-encoder model"), std::string::npos) << e.what();
  }
}

// embed_every N: the term named 'embed' is evaluated (and logged) only at multiples of N.
TEST(DeformRobustness, EmbedEveryEvaluatesTheTermOnlyEveryNIterations) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 12, 4);
  gg::DeformConfig c = small_config();
  c.iterations = 10;
  c.weights["2d"] = 0.0;
  c.weights["embed"] = 1.0;
  c.embed_every = 3;
  auto calls = std::make_shared<std::vector<int>>();
  class Counting : public gg::LossTerm {
   public:
    explicit Counting(std::shared_ptr<std::vector<int>> calls)
        : LossTerm("embed", gg::LossDomain::kPositions), calls_(std::move(calls)) {}
    double value_and_gradient(const gg::LossState& s, gg::MatX3d* grad, gg::LossLog& log) override {
      calls_->push_back(s.iteration);
      if (grad) grad->setZero(s.V.rows(), 3);
      log["embed"] = 0.5;
      return 0.5 * s.weight("embed");
    }

   private:
    std::shared_ptr<std::vector<int>> calls_;
  };
  const gg::DeformResult r = gg::deform_to_guide(tube, barrel_target(), c, {}, {}, [&](const gg::TermContext&) {
    std::vector<std::unique_ptr<gg::LossTerm>> terms;
    terms.push_back(std::make_unique<Counting>(calls));
    return terms;
  });
  EXPECT_EQ(*calls, (std::vector<int>{0, 3, 6, 9}));
  ASSERT_EQ(r.history.size(), 10u);
  for (const gg::IterationLog& log : r.history)
    EXPECT_EQ(log.terms.count("embed"), log.iteration % 3 == 0 ? 1u : 0u) << log.iteration;
}
