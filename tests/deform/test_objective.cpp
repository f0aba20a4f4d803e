// The deformation objective as the optimiser sees it: E(J, t) summed over every term with its
// scheduled weight, the position terms pulled back through the Poisson solve. Checked against
// central finite differences in (J, t) together, in the Chamfer decay phase and with `jac` on.
#include <gtest/gtest.h>

#include "gg/core/parallel.h"

#include <algorithm>
#include <cmath>

#include "gg/core/errors.h"
#include "gg/deform/deform.h"
#include "gg/deform/losses/laplacian_loss.h"
#include "gg/deform/objective.h"
#include "gg/geometry/align.h"
#include "gg/mesh/boundary_loops.h"
#include "gg/mesh/primitives.h"

namespace {

using gg::MatX3d;

struct Problem {
  MatX3d V0, G;
  gg::MatX3i F, GF;
  std::vector<std::vector<int>> loops;
};

Problem tube_and_barrel() {
  const gg::TriMesh tube = gg::make_tube(0.3, 1.0, 12, 5);
  const gg::TriMesh barrel = gg::make_loft(
      {{-0.5, 0.30, 0.30}, {-0.2, 0.45, 0.40}, {0.2, 0.45, 0.40}, {0.5, 0.30, 0.30}}, 16, 3);
  Problem s;
  s.V0 = gg::unit_box_frame(tube.V).to_frame(tube.V);
  s.F = tube.F;
  s.G = gg::unit_box_frame(barrel.V).to_frame(barrel.V);
  s.GF = barrel.F;
  for (const gg::BoundaryLoop& l : gg::boundary_loops(s.V0, s.F)) s.loops.push_back(l.vertices);
  return s;
}

gg::DeformConfig objective_config() {
  gg::DeformConfig c;
  c.iterations = 100;
  c.cd_decay_start = 20;  // iteration 60 is in the decay phase
  c.mesh_samples = 600;
  c.guide_samples = 600;
  // Weights away from 1, so a term whose weight is applied to its value but not its gradient
  // (or the other way round) shows up in the finite differences.
  c.weights = {{"cd", 40.0}, {"cdrev", 30.0}, {"lap", 1.3}, {"triag", 0.8}, {"jac", 0.7},
               {"open", 1.5}, {"repel", 10.0}, {"2d", 0.0}, {"sil", 0.0}, {"embed", 0.0}};
  c.views = 2;
  c.view_size = 48;
  return c;
}

// A point away from the identity, so every regulariser has a non-zero value and gradient.
Eigen::MatrixXd perturbed_parameters(const gg::JacobianDeformer& d, double amp, std::uint64_t seed) {
  gg::Rng rng(seed);
  Eigen::MatrixXd P(3 * d.num_faces() + 1, 3);
  P.topRows(3 * d.num_faces()) = d.identity_jacobians();
  P.row(3 * d.num_faces()).setZero();
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (int k = 0; k < 3; ++k) P(i, k) += rng.uniform(-amp, amp);
  return P;
}

// Relative error of <grad, D> against the central difference of E along D, worst over `dirs`
// random directions in (J, t). Each evaluation restarts the random stream from the same seed,
// so the Chamfer samples are the same on both sides of the difference.
double worst_fd_error(gg::DeformObjective& obj, const Eigen::MatrixXd& P, int iteration, int dirs,
                      double h, double* value = nullptr, gg::LossLog* log_out = nullptr) {
  auto E = [&](const Eigen::MatrixXd& X, Eigen::MatrixXd* g, gg::LossLog* log) {
    gg::Rng rng(11);
    gg::LossLog l;
    const double e = obj.value_and_gradient(X, iteration, rng, g, log ? *log : l);
    return e;
  };
  Eigen::MatrixXd grad;
  gg::LossLog log;
  const double e0 = E(P, &grad, &log);
  if (value) *value = e0;
  if (log_out) *log_out = log;
  gg::Rng rng(5);
  double worst = 0.0;
  for (int t = 0; t < dirs; ++t) {
    Eigen::MatrixXd D(P.rows(), 3);
    for (Eigen::Index i = 0; i < D.rows(); ++i)
      for (int k = 0; k < 3; ++k) D(i, k) = rng.normal();
    D /= D.norm();
    const double fd = (E(P + h * D, nullptr, nullptr) - E(P - h * D, nullptr, nullptr)) / (2 * h);
    const double an = (grad.array() * D.array()).sum();
    worst = std::max(worst, std::abs(fd - an) / std::max({std::abs(an), std::abs(fd), 1e-3 * grad.norm()}));
  }
  return worst;
}

}  // namespace

TEST(DeformObjective, FullWeightedObjectiveMatchesFiniteDifferencesInJAndT) {
  const Problem s = tube_and_barrel();
  const gg::DeformConfig cfg = objective_config();
  const gg::JacobianDeformer deformer(s.V0, s.F);
  gg::DeformObjective obj = gg::make_deform_objective(deformer, s.G, s.GF, cfg, s.loops);
  const Eigen::MatrixXd P = perturbed_parameters(deformer, 0.03, 2);
  const int it = 60;
  const double sched = gg::chamfer_schedule(cfg, it);
  ASSERT_LT(sched, 0.95);
  ASSERT_GT(sched, cfg.cd_decay_final);

  double total = 0.0;
  gg::LossLog log;
  const double err = worst_fd_error(obj, P, it, 8, 1e-6, &total, &log);
  EXPECT_LT(err, 1e-5);

  // The total is every logged term times its scheduled weight: the schedule scales cd and cdrev
  // only, and every regulariser (and jac) contributes.
  for (const char* name : {"cd", "cdrev", "lap", "triag", "open", "jac"}) {
    ASSERT_TRUE(log.count(name)) << name;
    EXPECT_GT(log.at(name), 0.0) << name;
  }
  ASSERT_TRUE(log.count("repel"));
  double expected = sched * (cfg.weight("cd") * log["cd"] + cfg.weight("cdrev") * log["cdrev"]);
  for (const char* name : {"lap", "triag", "open", "repel", "jac"}) expected += cfg.weight(name) * log[name];
  EXPECT_NEAR(total, expected, 1e-12 * std::abs(expected));
}

TEST(DeformObjective, ScheduleAndJacobianTermChangeValueAndGradientConsistently) {
  const Problem s = tube_and_barrel();
  gg::DeformConfig cfg = objective_config();
  const gg::JacobianDeformer deformer(s.V0, s.F);
  const Eigen::MatrixXd P = perturbed_parameters(deformer, 0.03, 3);
  gg::DeformObjective obj = gg::make_deform_objective(deformer, s.G, s.GF, cfg, s.loops);
  // Before the decay (weights at full strength) and at the last iteration (cd_decay_final).
  for (int it : {0, cfg.iterations - 1}) {
    EXPECT_LT(worst_fd_error(obj, P, it, 4, 1e-6), 1e-5) << "iteration " << it;
  }
  // Only the Jacobian term: its gradient reaches (J, t) without the Poisson solve; t gets none.
  for (auto& [name, w] : cfg.weights) w = name == "jac" ? 2.0 : 0.0;
  gg::DeformObjective jac_only = gg::make_deform_objective(deformer, s.G, s.GF, cfg, s.loops);
  gg::Rng rng(1);
  gg::LossLog log;
  Eigen::MatrixXd g;
  const double e = jac_only.value_and_gradient(P, 0, rng, &g, log);
  EXPECT_EQ(log.size(), 1u);
  EXPECT_NEAR(e, 2.0 * log["jac"], 1e-15);
  EXPECT_EQ(g.row(g.rows() - 1).norm(), 0.0);
  EXPECT_LT(worst_fd_error(jac_only, P, 0, 4, 1e-6), 1e-6);
}

TEST(DeformObjective, RenderTermsJoinTheSameObjective) {
  const Problem s = tube_and_barrel();
  gg::DeformConfig cfg = objective_config();
  cfg.weights["2d"] = 2.0;
  const gg::JacobianDeformer deformer(s.V0, s.F);
  gg::DeformObjective obj = gg::make_deform_objective(deformer, s.G, s.GF, cfg, s.loops);
  const Eigen::MatrixXd P = perturbed_parameters(deformer, 0.03, 4);
  double total = 0.0;
  gg::LossLog log;
  // Rasterised coverage is only piecewise smooth: a larger step and a looser bound.
  EXPECT_LT(worst_fd_error(obj, P, 10, 4, 1e-4, &total, &log), 5e-2);
  ASSERT_TRUE(log.count("2d"));
  EXPECT_GT(log["2d"], 0.0);
}

// Position terms that draw no random numbers run concurrently with those that do; the result
// must be the one of evaluating every term in order, for any thread count.
TEST(DeformObjective, ConcurrentTermsGiveTheSequentialResult) {
  const Problem s = tube_and_barrel();
  gg::DeformConfig cfg = objective_config();
  cfg.weights["2d"] = 2.0;
  const gg::JacobianDeformer deformer(s.V0, s.F);
  const Eigen::MatrixXd P = perturbed_parameters(deformer, 0.03, 6);
  const Eigen::Index nF = deformer.num_faces();
  auto evaluate = [&](int threads, Eigen::MatrixXd* g, gg::LossLog* log) {
    gg::set_num_threads(threads);
    gg::DeformObjective obj = gg::make_deform_objective(deformer, s.G, s.GF, cfg, s.loops);
    gg::Rng rng(5);
    const double e = obj.value_and_gradient(P, 0, rng, g, *log);
    gg::set_num_threads(0);
    return e;
  };
  Eigen::MatrixXd g1, g2;
  gg::LossLog l1, l2;
  const double e1 = evaluate(1, &g1, &l1);
  const double e2 = evaluate(2, &g2, &l2);
  EXPECT_EQ(e1, e2);
  EXPECT_EQ((g1 - g2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(l1, l2);

  // The definition: every active term in order, position terms first.
  gg::DeformObjective obj = gg::make_deform_objective(deformer, s.G, s.GF, cfg, s.loops);
  const MatX3d V = deformer.solve(P.topRows(3 * nF), P.row(3 * nF));
  gg::Rng rng(5);
  const gg::LossState state{V, P.topRows(3 * nF), 0, &rng, &obj.weights()};
  double expected = 0.0;
  int draws = 0, no_draws = 0;
  for (const gg::LossDomain domain : {gg::LossDomain::kPositions, gg::LossDomain::kJacobians}) {
    for (const auto& term : obj.terms()) {
      if (term->domain() != domain || !term->active(state)) continue;
      MatX3d g;
      gg::LossLog log;
      expected += term->value_and_gradient(state, &g, log);
      if (domain == gg::LossDomain::kPositions) ++(term->draws_random() ? draws : no_draws);
    }
  }
  EXPECT_EQ(e2, expected);
  EXPECT_GE(draws, 2);     // chamfer and 2d
  EXPECT_GE(no_draws, 3);  // lap, triag, open, repel
}

TEST(DeformObjective, TermsAreTimedAndInactiveTermsSkipped) {
  const Problem s = tube_and_barrel();
  gg::DeformConfig cfg = objective_config();
  cfg.weights["lap"] = 0.0;
  const gg::JacobianDeformer deformer(s.V0, s.F);
  gg::DeformObjective obj = gg::make_deform_objective(deformer, s.G, s.GF, cfg, s.loops);
  gg::Rng rng(1);
  gg::LossLog log;
  Eigen::MatrixXd g;
  obj.value_and_gradient(perturbed_parameters(deformer, 0.01, 1), 0, rng, &g, log);
  EXPECT_FALSE(log.count("lap"));
  EXPECT_TRUE(log.count("triag"));
  EXPECT_TRUE(obj.seconds().count("chamfer"));
  EXPECT_TRUE(obj.seconds().count("backward"));
  EXPECT_FALSE(obj.seconds().count("lap"));
  EXPECT_THROW(obj.value_and_gradient(Eigen::MatrixXd::Zero(3, 3), 0, rng, &g, log),
               gg::InvalidInputError);
}

TEST(LossTerm, AWeightedTermScalesValueAndGradientAndLogsTheUnweightedValue) {
  const gg::TriMesh m = gg::make_grid(1.0, 1.0, 4, 4);
  gg::LaplacianLoss lap(m.V, m.F);
  MatX3d V = m.V;
  V(7, 2) += 0.1;
  const Eigen::MatrixXd none;
  gg::LossLog log1, log3;
  MatX3d g1, g3;
  const double e1 = lap.value_and_gradient({V, none}, &g1, log1);
  gg::LossWeights w({{"lap", 3.0}});
  const double e3 = lap.value_and_gradient({V, none, 0, nullptr, &w}, &g3, log3);
  EXPECT_GT(e1, 0.0);
  EXPECT_DOUBLE_EQ(e3, 3.0 * e1);
  EXPECT_DOUBLE_EQ(log3["lap"], e1);
  EXPECT_LT((g3 - 3.0 * g1).norm(), 1e-14);
  EXPECT_EQ(lap.name(), "lap");
  EXPECT_EQ(lap.domain(), gg::LossDomain::kPositions);
}
