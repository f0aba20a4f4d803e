#include "gg/mesh/edges.h"

#include <algorithm>
#include <array>
#include <tuple>

namespace gg {

EdgeTopology build_edge_topology(const Eigen::Ref<const MatX3i>& F) {
  const int nf = static_cast<int>(F.rows());
  struct HalfEdge {
    int a, b, f, k;
  };
  std::vector<HalfEdge> h;
  h.reserve(static_cast<std::size_t>(nf) * 3);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int u = F(f, k), v = F(f, (k + 1) % 3);
      if (u == v) continue;
      h.push_back({std::min(u, v), std::max(u, v), f, k});
    }
  }
  std::sort(h.begin(), h.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return std::tie(x.a, x.b, x.f, x.k) < std::tie(y.a, y.b, y.f, y.k);
  });
  EdgeTopology t;
  t.FE = MatX3i::Constant(nf, 3, -1);
  std::vector<std::array<int, 2>> edges;
  t.edge_faces.reserve(h.size());
  t.edge_corners.reserve(h.size());
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (i == 0 || h[i].a != h[i - 1].a || h[i].b != h[i - 1].b) {
      t.edge_face_start.push_back(static_cast<int>(i));
      edges.push_back({h[i].a, h[i].b});
    }
    const int e = static_cast<int>(edges.size()) - 1;
    t.FE(h[i].f, h[i].k) = e;
    t.edge_faces.push_back(h[i].f);
    t.edge_corners.push_back(h[i].k);
  }
  t.edge_face_start.push_back(static_cast<int>(h.size()));
  t.E.resize(static_cast<Eigen::Index>(edges.size()), 2);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    t.E(static_cast<Eigen::Index>(e), 0) = edges[e][0];
    t.E(static_cast<Eigen::Index>(e), 1) = edges[e][1];
  }
  return t;
}

}  // namespace gg
