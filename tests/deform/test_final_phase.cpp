// The final phase of a deformation: the weights' final factors (final_weights), the averaged
// result (average_iterations), the weights of the stage that starts from a coarse copy, and the
// polish threshold that follows the template's own triangles (polish_max_angle).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "deform/test_loss_common.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/deform/deform.h"
#include "gg/deform/deform_config.h"
#include "gg/geometry/align.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"
#include "gg/mesh/quality.h"

namespace {

using gg::MatX3d;

gg::TriMesh barrel() { return gg::test::barrel_guide(); }

gg::DeformConfig quick_config() {
  gg::DeformConfig c;
  c.mesh_samples = c.guide_samples = 800;
  c.views = 1;
  c.view_size = 48;
  c.coarse_view_size = 24;
  c.polish_min_angle = 0.0;
  return c;
}

// Reads nothing into the objective (value 0, zero gradient) but records, per iteration, the
// scheduled weights every term sees. It answers to the weight "embed", which the test turns on.
class WeightRecorder : public gg::LossTerm {
 public:
  using Table = std::map<int, std::map<std::string, double>>;
  explicit WeightRecorder(std::shared_ptr<Table> seen)
      : LossTerm("embed", gg::LossDomain::kPositions), seen_(std::move(seen)) {}
  bool draws_random() const override { return false; }
  double value_and_gradient(const gg::LossState& s, MatX3d* grad, gg::LossLog& log) override {
    for (const char* w : {"cd", "cdrev", "sil", "lap", "open"})
      (*seen_)[s.iteration][w] = s.weight(w);
    if (grad) grad->setZero(s.V.rows(), 3);
    log["embed"] = 0.0;
    return 0.0;
  }

 private:
  std::shared_ptr<Table> seen_;
};

gg::TermFactory recorder(std::shared_ptr<WeightRecorder::Table> seen) {
  return [seen](const gg::TermContext&) {
    std::vector<std::unique_ptr<gg::LossTerm>> terms;
    terms.push_back(std::make_unique<WeightRecorder>(seen));
    return terms;
  };
}

}  // namespace

TEST(FinalPhase, SilhouetteWeightRisesWhileTheChamferWeightFalls) {
  gg::DeformConfig c;
  c.iterations = 101;
  c.cd_decay_start = 50;
  c.cd_decay_final = 0.5;
  c.final_weights = {{"sil", 3.0}, {"open", 0.0}};
  EXPECT_DOUBLE_EQ(gg::final_weight_schedule(c, "sil", 0), 1.0);
  EXPECT_DOUBLE_EQ(gg::final_weight_schedule(c, "sil", 50), 1.0);
  EXPECT_DOUBLE_EQ(gg::final_weight_schedule(c, "sil", 75), 2.0);
  EXPECT_DOUBLE_EQ(gg::final_weight_schedule(c, "sil", 100), 3.0);
  EXPECT_DOUBLE_EQ(gg::final_weight_schedule(c, "open", 75), 0.5);
  EXPECT_DOUBLE_EQ(gg::final_weight_schedule(c, "lap", 100), 1.0);
  EXPECT_DOUBLE_EQ(gg::chamfer_schedule(c, 75), 0.75);
  EXPECT_DOUBLE_EQ(gg::chamfer_schedule(c, 100), 0.5);
}

// With the convergence stop, the weights change over cd_decay_length iterations after the first
// convergence and then stay at their final values.
TEST(FinalPhase, TermsSeeTheScheduledWeightsWithTheStop) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 12, 4);
  gg::DeformConfig c = quick_config();
  c.iterations = 200;
  c.stop_window = 10;
  c.stop_min_iterations = 20;
  c.stop_rel_change = 1.0;  // converged at the first test of each phase
  c.stop_iou_change = 1.0;
  c.cd_decay_length = 20;
  c.cd_decay_final = 0.5;
  c.final_weights = {{"sil", 2.0}, {"open", 10.0}};
  c.weights["sil"] = 3.0;  // no image: no silhouette term, but its weight is still scheduled
  c.weights["embed"] = 1.0;
  auto seen = std::make_shared<WeightRecorder::Table>();
  const gg::DeformResult r = gg::deform_to_guide(tube, barrel(), c, {}, {}, recorder(seen));
  ASSERT_EQ(r.convergence.size(), 2u);
  const int start = r.convergence[0].iteration;
  EXPECT_EQ(start, 20);
  EXPECT_DOUBLE_EQ(seen->at(start - 1).at("sil"), 3.0);
  EXPECT_DOUBLE_EQ(seen->at(start - 1).at("cd"), 50.0);
  EXPECT_DOUBLE_EQ(seen->at(start - 1).at("open"), 1.0);
  EXPECT_DOUBLE_EQ(seen->at(start + 10).at("sil"), 4.5);
  EXPECT_DOUBLE_EQ(seen->at(start + 10).at("open"), 5.5);
  EXPECT_DOUBLE_EQ(seen->at(start + 10).at("cdrev"), 37.5);
  EXPECT_DOUBLE_EQ(seen->at(r.iterations_run - 1).at("sil"), 6.0);
  EXPECT_DOUBLE_EQ(seen->at(r.iterations_run - 1).at("cd"), 25.0);
  EXPECT_DOUBLE_EQ(seen->at(r.iterations_run - 1).at("open"), 10.0);
  EXPECT_DOUBLE_EQ(seen->at(r.iterations_run - 1).at("lap"), 1.0);
}

// From a coarse copy's shape the template runs at full Chamfer weight, the copy's final factors
// for the other weights and the Laplacian weight scaled by the ratio of face counts.
TEST(FinalPhase, TheStageFromACoarseCopyKeepsTheCopysFinalWeights) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh templ = gg::make_tshirt_mesh({.edge_length = 0.03});
  gg::DeformConfig c = quick_config();
  c.iterations = 150;
  c.stop_window = 10;
  c.stop_min_iterations = 20;
  c.stop_rel_change = 1.0;
  c.stop_iou_change = 1.0;
  c.cd_decay_length = 10;
  c.cd_decay_final = 0.5;
  c.final_weights = {{"sil", 2.0}, {"lap", 3.0}};
  c.weights["sil"] = 3.0;
  c.weights["embed"] = 1.0;
  c.coarse_mesh_faces = 400;
  c.fine_iterations = 5;
  auto seen = std::make_shared<WeightRecorder::Table>();
  const gg::DeformResult r =
      gg::deform_to_guide(templ, gg::make_dress_guide_mesh(), c, {}, {}, recorder(seen));
  ASSERT_GT(r.coarse_mesh.faces, 0) << r.coarse_mesh.skipped;
  ASSERT_EQ(r.iterations_run, 5);
  // The recorder's table is keyed by each run's own iteration: the template's overwrote the
  // copy's first five.
  for (int it = 0; it < 5; ++it) {
    EXPECT_DOUBLE_EQ(seen->at(it).at("cd"), 50.0);
    EXPECT_DOUBLE_EQ(seen->at(it).at("sil"), 6.0);
    EXPECT_NEAR(seen->at(it).at("lap"), 3.0 * double(r.coarse_mesh.faces) / double(templ.F.rows()),
                1e-14);
    EXPECT_DOUBLE_EQ(seen->at(it).at("open"), 1.0);
  }
}

// average_iterations N: the result is the mean of the final phase's iterates while there are at
// most N, then their exponential moving average; the Poisson solve is linear, so that is the
// same average of the solved shapes the progress callback saw.
TEST(FinalPhase, ResultIsTheAverageOfTheFinalPhasesIterates) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 12, 4);
  const gg::TriMesh target = barrel();
  const gg::Similarity to_guide = gg::unit_box_frame(target.V);
  gg::DeformConfig c = quick_config();
  c.iterations = 24;
  c.cd_decay_start = 14;  // without the stop the final phase starts here
  std::vector<MatX3d> iterates;
  auto record = [&](const gg::IterationLog& log, const MatX3d& V, const gg::MatX3i&) {
    if (log.iteration >= c.cd_decay_start) iterates.push_back(to_guide.from_frame(V));
  };

  c.average_iterations = 100;
  const gg::DeformResult mean_run = gg::deform_to_guide(tube, target, c, {}, record);
  ASSERT_EQ(iterates.size(), 10u);
  EXPECT_EQ(mean_run.averaged_iterations, 10);
  MatX3d mean = MatX3d::Zero(tube.V.rows(), 3);
  for (const MatX3d& V : iterates) mean += V / double(iterates.size());
  EXPECT_LT((mean_run.V - mean).cwiseAbs().maxCoeff(), 1e-9);

  iterates.clear();
  c.average_iterations = 3;
  const gg::DeformResult ema_run = gg::deform_to_guide(tube, target, c, {}, record);
  ASSERT_EQ(iterates.size(), 10u);
  MatX3d ema = iterates[0];
  for (std::size_t k = 1; k < iterates.size(); ++k)
    ema += (iterates[k] - ema) / double(std::min<std::size_t>(k + 1, 3));
  EXPECT_LT((ema_run.V - ema).cwiseAbs().maxCoeff(), 1e-9);
  // The two averages differ, and the same run without averaging is neither.
  EXPECT_GT((ema_run.V - mean_run.V).cwiseAbs().maxCoeff(), 1e-6);
  c.average_iterations = 0;
  const gg::DeformResult last = gg::deform_to_guide(tube, target, c);
  EXPECT_EQ(last.averaged_iterations, 0);
  EXPECT_GT((last.V - mean_run.V).cwiseAbs().maxCoeff(), 1e-6);
}

// polish_max_angle: the polish threshold is the template's 1st-percentile smallest angle, kept
// between polish_min_angle and polish_max_angle.
TEST(FinalPhase, PolishThresholdFollowsTheTemplatesOwnTriangles) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh templ = gg::make_tshirt_mesh({.edge_length = 0.04});
  const double p01 = gg::summarize(gg::triangle_min_angles(templ.V, templ.F)).p01;
  ASSERT_GT(p01, 21.0);
  ASSERT_LT(p01, 59.0);
  gg::DeformConfig c = quick_config();
  c.iterations = 20;
  c.polish_min_angle = 20.0;
  const gg::TriMesh guide = gg::make_dress_guide_mesh();
  EXPECT_DOUBLE_EQ(gg::deform_to_guide(templ, guide, c).polish.threshold_deg, 20.0);
  c.polish_max_angle = 59.0;
  const gg::DeformResult up = gg::deform_to_guide(templ, guide, c);
  EXPECT_NEAR(up.polish.threshold_deg, p01, 1e-12);
  // Triangles left below the threshold are never worse than before.
  EXPECT_GE(up.polish.min_angle_after, up.polish.min_angle_before);
  EXPECT_LE(up.polish.faces_below_after, up.polish.faces_below_before);
  c.polish_max_angle = 21.0;
  EXPECT_DOUBLE_EQ(gg::deform_to_guide(templ, guide, c).polish.threshold_deg, 21.0);
}

TEST(FinalPhase, ConfigKeysAreReadAndChecked) {
  gg::DeformConfig defaults;
  defaults.final_weights = {{"open", 10.0}};
  const gg::DeformConfig c = gg::deform_config_from_json(
      {{"final_weights", {{"sil", 2.5}}}, {"average_iterations", 25}, {"polish_max_angle", 40.0}},
      "test", defaults);
  // Merged into the defaults' factors, as "weights" is.
  EXPECT_EQ(c.final_weights, (std::map<std::string, double>{{"open", 10.0}, {"sil", 2.5}}));
  EXPECT_EQ(c.average_iterations, 25);
  EXPECT_EQ(c.polish_max_angle, 40.0);
  const nlohmann::json j = gg::to_json(c);
  EXPECT_EQ(j.at("final_weights").at("sil"), 2.5);
  EXPECT_EQ(gg::deform_config_from_json(j, "test").final_weights, c.final_weights);
  EXPECT_EQ(j.at("average_iterations"), 25);
  EXPECT_EQ(j.at("polish_max_angle"), 40.0);
  EXPECT_THROW(gg::deform_config_from_json({{"final_weights", {{"sil", -1.0}}}}, "test"),
               gg::InvalidInputError);
  EXPECT_THROW(gg::deform_config_from_json({{"final_weights", {{"silhouette", 2.0}}}}, "test"),
               gg::InvalidInputError);
  EXPECT_THROW(gg::deform_config_from_json({{"final_weights", {{"cd", 0.5}}}}, "test"),
               gg::InvalidInputError);
  EXPECT_THROW(gg::deform_config_from_json({{"final_weights", 2.0}}, "test"),
               gg::InvalidInputError);
  EXPECT_THROW(gg::deform_config_from_json({{"average_iterations", -2}}, "test"),
               gg::InvalidInputError);
  EXPECT_THROW(gg::deform_config_from_json({{"polish_max_angle", 60.0}}, "test"),
               gg::InvalidInputError);
}
