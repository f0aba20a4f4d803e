#include "gg/mesh/delaunay_2d.h"

#include <Eigen/Geometry>

#include "gg/core/errors.h"

namespace gg {

double orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

namespace {
using P2 = Eigen::Vector2d;

bool in_circle(const P2& a, const P2& b, const P2& c, const P2& d) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y();
  const double det = (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy) -
                     (bdx * bdx + bdy * bdy) * (adx * cdy - cdx * ady) +
                     (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady);
  return det > 0;
}

}  // namespace

// Bowyer-Watson Delaunay triangulation of points (inserted in the given order), counter-clockwise
// triangles. Neighbour i of a triangle lies across the edge opposite its vertex i.
std::vector<Eigen::Vector3i> delaunay_triangulation(const std::vector<P2>& in) {
  struct Tri {
    int v[3];
    int n[3];
    bool alive;
  };
  std::vector<P2> P = in;
  const int np = static_cast<int>(in.size());
  Eigen::AlignedBox2d box;
  for (const P2& p : in) box.extend(p);
  const P2 c = box.center();
  const double r = 50.0 * box.sizes().maxCoeff() + 1.0;
  P.push_back(c + P2(-2 * r, -r));
  P.push_back(c + P2(2 * r, -r));
  P.push_back(c + P2(0, 2 * r));
  std::vector<Tri> T;
  T.push_back({{np, np + 1, np + 2}, {-1, -1, -1}, true});
  int last = 0;
  std::vector<int> cavity, stack;
  std::vector<int> mark;
  struct Bnd {
    int a, b, out;
  };
  std::vector<Bnd> bnd;
  for (int ip = 0; ip < np; ++ip) {
    const P2& p = P[ip];
    // Visibility walk to the triangle containing p.
    int t = last;
    for (int steps = 0;; ++steps) {
      int next = -1;
      for (int i = 0; i < 3 && next < 0; ++i) {
        if (orient2d(P[T[t].v[(i + 1) % 3]], P[T[t].v[(i + 2) % 3]], p) < 0) next = T[t].n[i];
      }
      if (next < 0) break;
      t = next;
      if (steps > 4 * static_cast<int>(T.size())) throw TopologyError("delaunay_triangulation: point location failed (duplicate or non-finite points?)");
    }
    mark.resize(T.size(), 0);
    cavity.clear();
    stack = {t};
    mark[t] = 1;
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      cavity.push_back(u);
      for (int i = 0; i < 3; ++i) {
        const int nb = T[u].n[i];
        if (nb < 0 || mark[nb]) continue;
        if (in_circle(P[T[nb].v[0]], P[T[nb].v[1]], P[T[nb].v[2]], p)) {
          mark[nb] = 1;
          stack.push_back(nb);
        }
      }
    }
    bnd.clear();
    for (int u : cavity) {
      for (int i = 0; i < 3; ++i) {
        const int nb = T[u].n[i];
        if (nb >= 0 && mark[nb]) continue;
        bnd.push_back({T[u].v[(i + 1) % 3], T[u].v[(i + 2) % 3], nb});
      }
    }
    for (int u : cavity) {
      T[u].alive = false;
      mark[u] = 0;
    }
    const int first = static_cast<int>(T.size());
    for (const Bnd& e : bnd) {
      const int id = static_cast<int>(T.size());
      T.push_back({{e.a, e.b, ip}, {-1, -1, e.out}, true});
      if (e.out >= 0) {
        for (int i = 0; i < 3; ++i) {
          const int oa = T[e.out].v[(i + 1) % 3], ob = T[e.out].v[(i + 2) % 3];
          if (oa == e.b && ob == e.a) T[e.out].n[i] = id;
        }
      }
    }
    // Link the new triangles around p: (a,b,p)'s edge b->p meets the triangle starting at b.
    const int count = static_cast<int>(T.size()) - first;
    for (int x = first; x < first + count; ++x) {
      for (int y = first; y < first + count; ++y) {
        if (T[y].v[0] == T[x].v[1]) T[x].n[0] = y;  // across edge (b, p)
        if (T[y].v[1] == T[x].v[0]) T[x].n[1] = y;  // across edge (p, a)
      }
    }
    last = first;
  }
  std::vector<Eigen::Vector3i> out;
  for (const Tri& t : T) {
    if (!t.alive || t.v[0] >= np || t.v[1] >= np || t.v[2] >= np) continue;
    out.emplace_back(t.v[0], t.v[1], t.v[2]);
  }
  return out;
}

}  // namespace gg
