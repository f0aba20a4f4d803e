#include "gg/deform/convergence.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/core.h>

namespace gg {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mean of v[b, e), skipping NaN; NaN when every value is NaN.
double mean(const std::vector<double>& v, std::size_t b, std::size_t e) {
  double s = 0.0;
  int n = 0;
  for (std::size_t i = b; i < e; ++i) {
    if (std::isnan(v[i])) continue;
    s += v[i];
    ++n;
  }
  return n == 0 ? kNaN : s / n;
}
}  // namespace

ConvergenceMonitor::ConvergenceMonitor(const ConvergenceOptions& options)
    : options_(options), rel_(kNaN), d_iou_(kNaN) {}

void ConvergenceMonitor::restart() {
  totals_.clear();
  ious_.clear();
  converged_ = false;
}

bool ConvergenceMonitor::add(double total, double iou) {
  totals_.push_back(total);
  ious_.push_back(iou);
  if (converged_) return true;
  const int w = options_.window;
  const std::size_t n = totals_.size();
  if (w <= 0 || n < std::size_t(std::max(options_.min_iterations, 2 * w))) return false;
  const double prev = mean(totals_, n - 2 * w, n - w), last = mean(totals_, n - w, n);
  rel_ = (prev - last) / std::max(std::abs(prev), 1e-300);
  const double iou_prev = mean(ious_, n - 2 * w, n - w), iou_last = mean(ious_, n - w, n);
  d_iou_ = std::isnan(iou_prev) || std::isnan(iou_last) ? kNaN : std::abs(iou_last - iou_prev);
  converged_ = rel_ < options_.rel_change && (std::isnan(d_iou_) || d_iou_ < options_.iou_change);
  return converged_;
}

std::string ConvergenceMonitor::describe() const {
  std::string s = fmt::format("loss {:+.2f}%", -100.0 * rel_);
  if (!std::isnan(d_iou_)) s += fmt::format(" and silhouette IoU {:.4f}", d_iou_);
  return s + fmt::format(" over the last {} iterations", options_.window);
}

}  // namespace gg
