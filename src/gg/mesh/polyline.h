// 2D polyline helpers for building outlines (sewing-panel edges, openings): corner rounding,
// elliptical arcs, arc-length resampling, anchored smoothing of closed outlines,
// point-in-polygon and point-to-segment distance.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace gg {

// Rounds the interior corners of the open polyline p with circular arcs of the given radius (25
// points per arc); the end points are kept. Fewer than 3 points or radius <= 0: p unchanged.
std::vector<Eigen::Vector2d> round_corners(const std::vector<Eigen::Vector2d>& p, double radius);

// n + 1 points c + (rx cos t, ry sin t) for t from t0 to t1 (both included).
std::vector<Eigen::Vector2d> ellipse_arc(Eigen::Vector2d c, double rx, double ry, double t0,
                                         double t1, int n = 48);

// Points along p at equal arc-length spacing close to h (round(length / h) segments, at least
// one), the end points exactly p's.
std::vector<Eigen::Vector2d> resample_polyline(const std::vector<Eigen::Vector2d>& p, double h);

// Even-odd rule; poly is a closed polygon (the closing edge is implied).
bool point_in_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p);

// Distance from p to the segment [a, b]; the nearest point goes to *closest when not null.
double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b, Eigen::Vector2d* closest = nullptr);

// Smooths the closed polygon P (#P by 2; the closing edge implied) `passes` times with the
// (1/4, 1/2, 1/4) kernel, each point kept within max_shift of where it started (the step that
// would take it farther is shortened onto that circle). Fewer than 3 points: P unchanged.
Eigen::MatrixX2d smooth_closed_polyline(const Eigen::Ref<const Eigen::MatrixX2d>& P, int passes,
                                        double max_shift);

}  // namespace gg
