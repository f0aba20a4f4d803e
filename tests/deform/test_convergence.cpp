// The convergence stop: the window test on synthetic loss curves, and a deformation run that ends
// on it before its upper bound of iterations.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gg/core/log.h"
#include "gg/deform/convergence.h"
#include "gg/deform/deform.h"
#include "gg/mesh/garment_shapes.h"
#include "gg/mesh/primitives.h"

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Convergence, DecreasingLossIsNotConvergedFlatLossIs) {
  gg::ConvergenceMonitor m({.window = 10, .rel_change = 0.01, .iou_change = 0.01, .min_iterations = 20});
  // 5% per window: never converged.
  int it = 0;
  for (; it < 60; ++it) EXPECT_FALSE(m.add(std::pow(0.95, it / 10.0), kNaN)) << it;
  EXPECT_NEAR(m.rel_change(), 0.05, 1e-3);
  EXPECT_TRUE(std::isnan(m.iou_change()));
  // Flat from here: converged once two flat windows are in.
  m.restart();
  for (int i = 0; i < 19; ++i) EXPECT_FALSE(m.add(1.0 + 0.001 * (i % 2), kNaN)) << i;
  EXPECT_TRUE(m.add(1.0, kNaN));
  EXPECT_LT(std::abs(m.rel_change()), 0.01);
  EXPECT_TRUE(m.converged());
  EXPECT_NE(m.describe().find("over the last 10 iterations"), std::string::npos) << m.describe();
}

TEST(Convergence, MovingIouBlocksTheStop) {
  gg::ConvergenceMonitor m({.window = 10, .rel_change = 0.01, .iou_change = 0.005, .min_iterations = 0});
  // Flat loss, IoU still rising by 0.01 per window.
  for (int i = 0; i < 40; ++i) EXPECT_FALSE(m.add(2.0, 0.8 + 0.001 * i)) << i;
  EXPECT_NEAR(m.iou_change(), 0.01, 1e-9);
  m.restart();
  for (int i = 0; i < 19; ++i) EXPECT_FALSE(m.add(2.0, 0.9));
  EXPECT_TRUE(m.add(2.0, 0.9));
  EXPECT_NEAR(m.iou_change(), 0.0, 1e-12);
}

TEST(Convergence, MinimumIterationsAndWindowOff) {
  gg::ConvergenceMonitor m({.window = 5, .rel_change = 0.01, .iou_change = 0.01, .min_iterations = 30});
  for (int i = 0; i < 29; ++i) EXPECT_FALSE(m.add(1.0, kNaN)) << i;
  EXPECT_TRUE(m.add(1.0, kNaN));
  gg::ConvergenceMonitor off({.window = 0});
  for (int i = 0; i < 200; ++i) EXPECT_FALSE(off.add(1.0, kNaN));
}

TEST(Convergence, DeformationStopsBeforeItsUpperBound) {
  gg::set_verbosity(gg::Verbosity::kQuiet);
  const gg::TriMesh templ = gg::make_tshirt_mesh({.edge_length = 0.05});
  const gg::TriMesh guide = gg::make_dress_guide_mesh();
  gg::DeformConfig c;
  c.iterations = 2000;
  c.mesh_samples = c.guide_samples = 500;
  c.weights["2d"] = 0.0;
  c.stop_window = 20;
  c.stop_min_iterations = 40;
  c.stop_rel_change = 0.01;
  c.cd_decay_length = 30;
  const gg::DeformResult r = gg::deform_to_guide(templ, guide, c);
  EXPECT_TRUE(r.converged) << r.stop_reason;
  EXPECT_LT(r.iterations_run, c.iterations);
  EXPECT_NE(r.stop_reason.find("converged at iteration"), std::string::npos) << r.stop_reason;
  ASSERT_EQ(r.convergence.size(), 2u);
  // The decay phase lasts cd_decay_length iterations; the last phase needs two windows.
  EXPECT_GE(r.iterations_run, r.convergence[0].iteration + c.cd_decay_length + 2 * c.stop_window - 1);
  EXPECT_EQ(r.convergence[1].iteration, r.iterations_run);
  ASSERT_EQ(int(r.history.size()), r.iterations_run);

  // Off: the same config runs every iteration of a shorter bound.
  c.stop_window = 0;
  c.iterations = 60;
  const gg::DeformResult full = gg::deform_to_guide(templ, guide, c);
  EXPECT_FALSE(full.converged);
  EXPECT_EQ(full.iterations_run, 60);
  EXPECT_TRUE(full.convergence.empty());
}

}  // namespace
