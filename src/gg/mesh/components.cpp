#include "gg/mesh/components.h"

#include <numeric>
#include <vector>

namespace gg {
namespace {

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

Components connected_components(const Eigen::Ref<const MatX3i>& F, const EdgeTopology& topo,
                                int num_vertices) {
  const int nf = static_cast<int>(F.rows());
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  for (int e = 0; e < topo.num_edges(); ++e) {
    const int s = topo.edge_face_start[e];
    for (int i = s + 1; i < topo.edge_face_start[e + 1]; ++i) {
      int a = find_root(parent, topo.edge_faces[s]), b = find_root(parent, topo.edge_faces[i]);
      if (a == b) continue;
      if (b < a) std::swap(a, b);
      parent[b] = a;  // the root is always the lowest face of its set
    }
  }
  Components c;
  c.face_component.resize(nf);
  std::vector<int> id(nf, -1);
  for (int f = 0; f < nf; ++f) {
    const int r = find_root(parent, f);
    if (id[r] < 0) id[r] = c.count++;
    c.face_component(f) = id[r];
  }
  c.vertex_component = Eigen::VectorXi::Constant(num_vertices, -1);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      int& vc = c.vertex_component(F(f, k));
      if (vc < 0 || c.face_component(f) < vc) vc = c.face_component(f);
    }
  }
  return c;
}

Components connected_components(const Eigen::Ref<const MatX3i>& F, int num_vertices) {
  return connected_components(F, build_edge_topology(F), num_vertices);
}

}  // namespace gg
