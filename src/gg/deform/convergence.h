// The deformation's convergence stop: the optimiser ends a run when the total loss and the
// silhouette IoU have flattened, measured over a window of iterations, instead of always running
// its upper bound of iterations. Window means smooth out the noise of the randomly drawn views and
// surface samples.
#pragma once

#include <string>
#include <vector>

namespace gg {

struct ConvergenceOptions {
  int window = 50;            // iterations per window; 0 = never converged (run the upper bound)
  double rel_change = 0.005;  // converged when the mean total fell by less than this fraction
  double iou_change = 0.002;  // ... and the mean silhouette IoU moved by less than this
  int min_iterations = 100;   // iterations of a phase before the first test (at least 2 windows)
};

// Usage: add() once per accepted iteration; restart() when the objective changes (a weight
// schedule moves), so that windows never mix two objectives.
//
// The test compares the means of the last two windows: with L_prev and L_last the mean totals,
// rel = (L_prev - L_last) / |L_prev| (how much the loss still decreases per window) and
// d_iou = |IoU_last - IoU_prev|. It is converged when rel < rel_change and d_iou < iou_change,
// after at least max(min_iterations, 2 window) iterations of the phase. Iterations without an IoU
// (NaN: no silhouette term) skip the IoU test.
class ConvergenceMonitor {
 public:
  explicit ConvergenceMonitor(const ConvergenceOptions& options = {});

  // Forgets the values of the current phase.
  void restart();
  // total: the iteration's weighted total; iou: its silhouette IoU in [0, 1] or NaN.
  // Returns true when the phase has converged (and keeps returning true until restart()).
  bool add(double total, double iou);

  bool converged() const { return converged_; }
  int phase_iterations() const { return int(totals_.size()); }
  // The last test's numbers (NaN before the first test).
  double rel_change() const { return rel_; }
  double iou_change() const { return d_iou_; }
  // "loss -0.12% and silhouette IoU 0.0004 over the last 50 iterations" (for stop reasons).
  std::string describe() const;

 private:
  ConvergenceOptions options_;
  std::vector<double> totals_, ious_;
  double rel_, d_iou_;
  bool converged_ = false;
};

}  // namespace gg
