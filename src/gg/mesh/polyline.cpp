#include "gg/mesh/polyline.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gg {
namespace {
using P2 = Eigen::Vector2d;
}  // namespace

// Rounds the interior corners of a polyline with circular arcs of the given radius.
std::vector<Eigen::Vector2d> round_corners(const std::vector<P2>& p, double radius) {
  if (p.size() < 3 || radius <= 0) return p;
  std::vector<P2> out = {p.front()};
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    const P2 a = (p[i - 1] - p[i]).normalized(), b = (p[i + 1] - p[i]).normalized();
    const double ang = std::acos(std::clamp(a.dot(b), -1.0, 1.0));  // interior angle at the corner
    const double t = radius / std::tan(0.5 * ang);                  // tangent length
    const P2 s = p[i] + a * t, e = p[i] + b * t;
    const P2 c = p[i] + (a + b).normalized() * (radius / std::sin(0.5 * ang));
    double a0 = std::atan2(s.y() - c.y(), s.x() - c.x());
    double a1 = std::atan2(e.y() - c.y(), e.x() - c.x());
    double da = a1 - a0;
    while (da > std::numbers::pi) da -= 2 * std::numbers::pi;
    while (da < -std::numbers::pi) da += 2 * std::numbers::pi;
    const int n = 24;
    for (int k = 0; k <= n; ++k) {
      const double th = a0 + da * k / n;
      out.push_back(c + radius * P2(std::cos(th), std::sin(th)));
    }
  }
  out.push_back(p.back());
  return out;
}

std::vector<Eigen::Vector2d> ellipse_arc(Eigen::Vector2d c, double rx, double ry, double t0,
                                         double t1, int n) {
  std::vector<P2> out;
  for (int k = 0; k <= n; ++k) {
    const double t = t0 + (t1 - t0) * k / n;
    out.push_back(c + P2(rx * std::cos(t), ry * std::sin(t)));
  }
  return out;
}

// Points along a polyline at (nearly) equal arc-length spacing close to h, endpoints included.
std::vector<Eigen::Vector2d> resample_polyline(const std::vector<P2>& p, double h) {
  std::vector<double> s = {0.0};
  for (std::size_t i = 1; i < p.size(); ++i) s.push_back(s.back() + (p[i] - p[i - 1]).norm());
  const int n = std::max(1, static_cast<int>(std::lround(s.back() / h)));
  std::vector<P2> out;
  std::size_t j = 1;
  for (int k = 0; k <= n; ++k) {
    const double t = s.back() * k / n;
    while (j + 1 < p.size() && s[j] < t) ++j;
    const double seg = s[j] - s[j - 1];
    const double w = seg > 0 ? std::clamp((t - s[j - 1]) / seg, 0.0, 1.0) : 0.0;
    out.push_back(p[j - 1] + w * (p[j] - p[j - 1]));
  }
  out.front() = p.front();
  out.back() = p.back();
  return out;
}

bool point_in_polygon(const std::vector<P2>& poly, const P2& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const P2& a = poly[i];
    const P2& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b, Eigen::Vector2d* closest) {
  const P2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  const P2 q = a + t * ab;
  if (closest) *closest = q;
  return (p - q).norm();
}

Eigen::MatrixX2d smooth_closed_polyline(const Eigen::Ref<const Eigen::MatrixX2d>& P0, int passes,
                                        double max_shift) {
  const Eigen::Index n = P0.rows();
  Eigen::MatrixX2d P = P0;
  if (n < 3) return P;
  for (int pass = 0; pass < passes; ++pass) {
    Eigen::MatrixX2d Q(n, 2);
    for (Eigen::Index k = 0; k < n; ++k) {
      Q.row(k) = 0.5 * P.row(k) + 0.25 * (P.row((k + n - 1) % n) + P.row((k + 1) % n));
      const Eigen::RowVector2d d = Q.row(k) - P0.row(k);
      const double len = d.norm();
      if (len > max_shift) Q.row(k) = P0.row(k) + d * (max_shift / len);
    }
    P.swap(Q);
  }
  return P;
}

}  // namespace gg
