#include "gg/mesh/boundary_loops.h"

#include <algorithm>

#include <Eigen/Geometry>

namespace gg {

Eigen::Vector3d polygon_vector_area(const Eigen::Ref<const MatX3d>& V,
                                    const std::vector<int>& loop) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  const std::size_t n = loop.size();
  if (n < 3) return a;
  // Relative to the first point for accuracy far from the origin (same value in exact arithmetic).
  const Eigen::Vector3d o = V.row(loop[0]).transpose();
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector3d p = V.row(loop[i]).transpose() - o;
    const Eigen::Vector3d q = V.row(loop[i + 1]).transpose() - o;
    a += p.cross(q);
  }
  return 0.5 * a;
}

std::vector<BoundaryLoop> boundary_loops(const Eigen::Ref<const MatX3d>& V,
                                         const Eigen::Ref<const MatX3i>& F,
                                         const Connectivity& topo) {
  // Boundary half-edges (face f, corner k): from F(f,k) to F(f,(k+1)%3), indexed by edge order.
  struct Half {
    int f, k, from, to;
  };
  std::vector<Half> half;
  std::vector<int> half_of_edge(topo.num_edges(), -1);
  for (int e = 0; e < topo.num_edges(); ++e) {
    if (topo.num_edge_faces(e) != 1) continue;
    const int i = topo.edge_face_start[e];
    const int f = topo.edge_faces[i], k = topo.edge_corners[i];
    half_of_edge[e] = static_cast<int>(half.size());
    half.push_back({f, k, F(f, k), F(f, (k + 1) % 3)});
  }
  std::vector<BoundaryLoop> loops;
  if (half.empty()) return loops;
  // Outgoing boundary half-edges per vertex (CSR), for the fallback choice.
  const int nv = static_cast<int>(V.rows());
  std::vector<int> out_start(nv + 1, 0), out;
  for (const Half& h : half) ++out_start[h.from + 1];
  for (int v = 0; v < nv; ++v) out_start[v + 1] += out_start[v];
  out.resize(half.size());
  {
    std::vector<int> fill(out_start.begin(), out_start.end() - 1);
    for (std::size_t i = 0; i < half.size(); ++i) out[fill[half[i].from]++] = static_cast<int>(i);
  }
  std::vector<char> used(half.size(), 0);
  const int max_fan = static_cast<int>(F.rows()) + 1;

  // The boundary half-edge that leaves the head of half-edge h inside the same fan, or -1.
  auto fan_next = [&](int h) {
    int f = half[h].f, k = half[h].k;
    const int b = half[h].to;
    for (int step = 0; step < max_fan; ++step) {
      const int kk = (k + 1) % 3;  // corner of b in f; edge kk leaves b
      const int e = topo.FE(f, kk);
      if (e < 0) return -1;
      const int nfe = topo.num_edge_faces(e);
      if (nfe == 1) return half_of_edge[e];
      if (nfe != 2) return -1;
      const int s = topo.edge_face_start[e];
      int g = topo.edge_faces[s], kg = topo.edge_corners[s];
      if (g == f && kg == kk) g = topo.edge_faces[s + 1], kg = topo.edge_corners[s + 1];
      // A consistently oriented neighbour runs the edge back into b.
      if (F(g, (kg + 1) % 3) != b) return -1;
      f = g;
      k = kg;
    }
    return -1;
  };

  for (std::size_t start = 0; start < half.size(); ++start) {
    if (used[start]) continue;
    BoundaryLoop loop;
    int h = static_cast<int>(start);
    while (true) {
      used[h] = 1;
      loop.vertices.push_back(half[h].from);
      int next = fan_next(h);
      if (next >= 0 && used[next] && next != static_cast<int>(start)) next = -1;
      if (next < 0) {
        const int b = half[h].to;
        for (int i = out_start[b]; i < out_start[b + 1]; ++i) {
          if (!used[out[i]] || out[i] == static_cast<int>(start)) {
            next = out[i];
            if (!used[out[i]]) break;
          }
        }
      }
      if (next == static_cast<int>(start)) break;
      if (next < 0) {
        loop.closed = false;
        loop.vertices.push_back(half[h].to);
        break;
      }
      h = next;
    }
    const std::size_t n = loop.vertices.size();
    const std::size_t m = loop.closed ? n : n - 1;
    for (std::size_t i = 0; i < m; ++i) {
      loop.perimeter += (V.row(loop.vertices[(i + 1) % n]) - V.row(loop.vertices[i])).norm();
    }
    loop.area = loop.closed ? polygon_vector_area(V, loop.vertices).norm() : 0.0;
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<BoundaryLoop> boundary_loops(const Eigen::Ref<const MatX3d>& V,
                                         const Eigen::Ref<const MatX3i>& F) {
  return boundary_loops(V, F, build_connectivity(F, static_cast<int>(V.rows())));
}

}  // namespace gg
