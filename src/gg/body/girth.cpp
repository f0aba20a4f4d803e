#include "gg/body/girth.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

namespace gg::body {

double convex_hull_perimeter(std::vector<Eigen::Vector2d> P) {
  if (P.size() < 2) return 0.0;
  std::sort(P.begin(), P.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> H(2 * P.size());
  size_t k = 0;
  for (size_t i = 0; i < P.size(); ++i) {  // lower hull
    while (k >= 2 && cross(H[k - 2], H[k - 1], P[i]) <= 0) --k;
    H[k++] = P[i];
  }
  for (size_t i = P.size() - 1, t = k + 1; i > 0; --i) {  // upper hull
    while (k >= t && cross(H[k - 2], H[k - 1], P[i - 1]) <= 0) --k;
    H[k++] = P[i - 1];
  }
  double per = 0;
  for (size_t i = 0; i + 1 < k; ++i) per += (H[i + 1] - H[i]).norm();
  return per;
}

double mesh_girth(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F, double y,
                  const Eigen::Vector2d& centre) {
  // Section points live on edges (key: sorted vertex pair); each crossing face links two of them.
  using Key = std::pair<int, int>;
  std::map<Key, int> node;
  std::vector<Eigen::Vector2d> pts;
  std::vector<std::vector<int>> adj;
  auto point_on = [&](int a, int b) {
    const Key key(std::min(a, b), std::max(a, b));
    auto it = node.find(key);
    if (it != node.end()) return it->second;
    const double ya = V(a, 1) - y, yb = V(b, 1) - y;
    const double t = ya / (ya - yb);
    const Eigen::Vector3d p = V.row(a) + t * (V.row(b) - V.row(a));
    pts.emplace_back(p.x(), p.z());
    adj.emplace_back();
    const int id = static_cast<int>(pts.size()) - 1;
    node.emplace(key, id);
    return id;
  };
  for (int f = 0; f < F.rows(); ++f) {
    int crossing[2], n = 0;
    for (int e = 0; e < 3 && n < 2; ++e) {
      const int a = F(f, e), b = F(f, (e + 1) % 3);
      const bool sa = V(a, 1) >= y, sb = V(b, 1) >= y;
      if (sa != sb) crossing[n++] = point_on(a, b);
    }
    if (n == 2) {
      adj[crossing[0]].push_back(crossing[1]);
      adj[crossing[1]].push_back(crossing[0]);
    }
  }
  std::vector<char> seen(pts.size(), 0);
  double best = 0, best_area = 1e300;
  for (size_t s = 0; s < pts.size(); ++s) {
    if (seen[s]) continue;
    std::vector<int> loop;
    int prev = -1, cur = static_cast<int>(s);
    while (cur >= 0 && !seen[cur]) {
      seen[cur] = 1;
      loop.push_back(cur);
      int next = -1;
      for (int nb : adj[cur]) {
        if (nb != prev && !seen[nb]) {
          next = nb;
          break;
        }
      }
      prev = cur;
      cur = next;
    }
    if (loop.size() < 3) continue;
    // Even-odd point-in-polygon for the centre, and the loop's area.
    bool inside = false;
    double area = 0;
    for (size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
      const Eigen::Vector2d& a = pts[loop[i]];
      const Eigen::Vector2d& b = pts[loop[j]];
      area += a.x() * b.y() - b.x() * a.y();
      if ((a.y() > centre.y()) != (b.y() > centre.y()) &&
          centre.x() < (b.x() - a.x()) * (centre.y() - a.y()) / (b.y() - a.y()) + a.x()) {
        inside = !inside;
      }
    }
    area = std::abs(area) / 2;
    if (inside && area < best_area) {
      std::vector<Eigen::Vector2d> lp;
      for (int i : loop) lp.push_back(pts[i]);
      best = convex_hull_perimeter(lp);
      best_area = area;
    }
  }
  return best;
}

double implicit_girth(const std::function<double(const Eigen::Vector3d&)>& f, double y,
                      const Eigen::Vector2d& centre) {
  std::vector<Eigen::Vector2d> pts;
  const int rays = 360;
  for (int k = 0; k < rays; ++k) {
    const double th = 2 * std::numbers::pi * k / rays;
    const Eigen::Vector2d d(std::cos(th), std::sin(th));
    auto at = [&](double r) {
      return f(Eigen::Vector3d(centre.x() + r * d.x(), y, centre.y() + r * d.y()));
    };
    double lo = 0, hi = -1;
    for (double r = 0.004; r < 1.0; r += 0.004) {
      if (at(r) > 0) {
        hi = r;
        break;
      }
      lo = r;
    }
    if (hi < 0) continue;
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      (at(mid) > 0 ? hi : lo) = mid;
    }
    const double r = 0.5 * (lo + hi);
    pts.emplace_back(centre.x() + r * d.x(), centre.y() + r * d.y());
  }
  return convex_hull_perimeter(pts);
}

}  // namespace gg::body
