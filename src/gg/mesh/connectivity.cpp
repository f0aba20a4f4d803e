#include "gg/mesh/connectivity.h"

#include <algorithm>
#include <array>
#include <numeric>
#include <tuple>

#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg {
namespace {

// Union-find whose root is always the lowest element of its set.
class LowestRootSets {
 public:
  explicit LowestRootSets(int n) : parent_(static_cast<std::size_t>(n)) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent_[b] = a;
  }

 private:
  std::vector<int> parent_;
};

// Numbers the face sets by their lowest face and assigns each vertex the lowest id of its faces.
Components number_components(LowestRootSets& sets, const Eigen::Ref<const MatX3i>& F, int nv) {
  const int nf = static_cast<int>(F.rows());
  Components c;
  c.face_component.resize(nf);
  std::vector<int> id(static_cast<std::size_t>(nf), -1);
  for (int f = 0; f < nf; ++f) {
    const int r = sets.find(f);
    if (id[r] < 0) id[r] = c.count++;
    c.face_component(f) = id[r];
  }
  c.vertex_component = Eigen::VectorXi::Constant(nv, -1);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      int& vc = c.vertex_component(F(f, k));
      if (vc < 0 || c.face_component(f) < vc) vc = c.face_component(f);
    }
  }
  return c;
}

}  // namespace

Connectivity build_connectivity(const Eigen::Ref<const MatX3i>& F, int num_vertices) {
  const int nf = static_cast<int>(F.rows());
  int nv = num_vertices;
  if (nv < 0) nv = nf == 0 ? 0 : F.maxCoeff() + 1;
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      if (F(f, k) < 0 || F(f, k) >= nv) {
        throw InvalidInputError(fmt::format(
            "face {} references vertex {}, but the mesh has {} vertices", f, F(f, k), nv));
      }
    }
  }
  struct HalfEdge {
    int a, b, f, k;
  };
  std::vector<HalfEdge> h;
  h.reserve(3 * static_cast<std::size_t>(std::max(nf, 0)));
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
  Connectivity t;
  t.num_vertices = nv;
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

  // Vertex neighbours (CSR), each vertex's list in edge order.
  t.neighbor_start.assign(static_cast<std::size_t>(nv) + 1, 0);
  for (int e = 0; e < t.num_edges(); ++e) {
    ++t.neighbor_start[t.E(e, 0) + 1];
    ++t.neighbor_start[t.E(e, 1) + 1];
  }
  for (int v = 0; v < nv; ++v) t.neighbor_start[v + 1] += t.neighbor_start[v];
  t.neighbors.resize(static_cast<std::size_t>(2 * t.num_edges()));
  {
    std::vector<int> fill(t.neighbor_start.begin(), t.neighbor_start.end() - 1);
    for (int e = 0; e < t.num_edges(); ++e) {
      t.neighbors[fill[t.E(e, 0)]++] = t.E(e, 1);
      t.neighbors[fill[t.E(e, 1)]++] = t.E(e, 0);
    }
  }

  // Neighbours across manifold edges, and the face components through shared edges.
  t.adjacent.setConstant(nf, 3, -1);
  t.opposite.setConstant(nf, 3, -1);
  LowestRootSets by_edge(nf);
  for (int e = 0; e < t.num_edges(); ++e) {
    const int s = t.edge_face_start[e], n = t.num_edge_faces(e);
    for (int i = s + 1; i < s + n; ++i) by_edge.join(t.edge_faces[s], t.edge_faces[i]);
    if (n != 2) continue;
    const int f = t.edge_faces[s], kf = t.edge_corners[s];
    const int g = t.edge_faces[s + 1], kg = t.edge_corners[s + 1];
    t.adjacent(f, kf) = g;
    t.opposite(f, kf) = F(g, (kg + 2) % 3);
    t.adjacent(g, kg) = f;
    t.opposite(g, kg) = F(f, (kf + 2) % 3);
  }
  t.edge_components = number_components(by_edge, F, nv);

  // Face components through shared vertices: faces joined to the first face seen at each vertex.
  LowestRootSets by_vertex(nf);
  std::vector<int> first_face(static_cast<std::size_t>(nv), -1);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      int& ff = first_face[F(f, k)];
      if (ff < 0) {
        ff = f;
      } else {
        by_vertex.join(ff, f);
      }
    }
  }
  t.vertex_components = number_components(by_vertex, F, nv);
  return t;
}

}  // namespace gg
