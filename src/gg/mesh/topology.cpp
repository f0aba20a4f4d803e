#include "gg/mesh/topology.h"

#include <algorithm>

#include <Eigen/Geometry>
#include <numeric>
#include <tuple>

#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg {

std::vector<int> degenerate_faces(const Eigen::Ref<const MatX3d>& V,
                                  const Eigen::Ref<const MatX3i>& F) {
  std::vector<int> out;
  for (int f = 0; f < static_cast<int>(F.rows()); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (a == b || b == c || a == c) {
      out.push_back(f);
      continue;
    }
    const Eigen::RowVector3d e0 = V.row(b) - V.row(a), e1 = V.row(c) - V.row(a),
                             e2 = V.row(c) - V.row(b);
    const double longest2 = std::max({e0.squaredNorm(), e1.squaredNorm(), e2.squaredNorm()});
    if (e0.cross(e1).norm() <= 1e-12 * longest2) out.push_back(f);
  }
  return out;
}

std::vector<int> nonmanifold_vertices(const Eigen::Ref<const MatX3i>& F, const Connectivity& topo,
                                      int num_vertices) {
  const int nf = static_cast<int>(F.rows());
  std::vector<int> start(num_vertices + 1, 0), vf;
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ++start[F(f, k) + 1];
  for (int v = 0; v < num_vertices; ++v) start[v + 1] += start[v];
  vf.resize(static_cast<std::size_t>(start[num_vertices]));
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) vf[fill[F(f, k)]++] = f;  // faces ascend within each vertex
  }
  std::vector<int> out, parent;
  for (int v = 0; v < num_vertices; ++v) {
    const int b = start[v], n = start[v + 1] - b;
    if (n <= 1) continue;
    // Local union-find over the distinct faces around v.
    std::vector<int> faces(vf.begin() + b, vf.begin() + b + n);
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    parent.resize(faces.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto local = [&](int f) {
      return static_cast<int>(std::lower_bound(faces.begin(), faces.end(), f) - faces.begin());
    };
    auto root = [&](int x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (int f : faces) {
      for (int k = 0; k < 3; ++k) {
        if (F(f, k) != v) continue;
        for (int e : {topo.FE(f, k), topo.FE(f, (k + 2) % 3)}) {
          if (e < 0) continue;
          const int a = root(local(f));
          for (int i = topo.edge_face_start[e]; i < topo.edge_face_start[e + 1]; ++i) {
            const int g = root(local(topo.edge_faces[i]));
            if (g != a) parent[g] = a;
          }
        }
      }
    }
    int groups = 0;
    for (std::size_t i = 0; i < faces.size(); ++i) groups += root(static_cast<int>(i)) == static_cast<int>(i);
    if (groups > 1) out.push_back(v);
  }
  return out;
}

TopologyReport analyze_topology(const Eigen::Ref<const MatX3d>& V,
                                const Eigen::Ref<const MatX3i>& F) {
  const int nv = static_cast<int>(V.rows());
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= nv)) {
    throw InvalidInputError(fmt::format(
        "analyze_topology: faces reference vertex {}, but the mesh has {} vertices",
        F.minCoeff() < 0 ? F.minCoeff() : F.maxCoeff(), nv));
  }
  TopologyReport r;
  r.num_vertices = nv;
  r.num_faces = static_cast<int>(F.rows());
  r.edges = build_connectivity(F, nv);
  r.num_edges = r.edges.num_edges();
  for (int e = 0; e < r.num_edges; ++e) {
    const int n = r.edges.num_edge_faces(e);
    if (n == 1) {
      r.boundary_edges.push_back(e);
    } else if (n > 2) {
      r.nonmanifold_edges.push_back(e);
    } else {
      const int s = r.edges.edge_face_start[e];
      const bool fwd0 = r.edges.runs_forward(F, e, r.edges.edge_faces[s], r.edges.edge_corners[s]);
      const bool fwd1 =
          r.edges.runs_forward(F, e, r.edges.edge_faces[s + 1], r.edges.edge_corners[s + 1]);
      if (fwd0 == fwd1) r.inconsistent_edges.push_back(e);
    }
  }
  r.nonmanifold_vertices = nonmanifold_vertices(F, r.edges, nv);
  r.boundary_loops = boundary_loops(V, F, r.edges);
  r.components = r.edges.edge_components;

  std::vector<char> referenced(nv, 0);
  for (Eigen::Index i = 0; i < F.size(); ++i) referenced[F.data()[i]] = 1;
  for (int v = 0; v < nv; ++v) {
    if (referenced[v]) {
      ++r.num_referenced_vertices;
    } else {
      r.unreferenced_vertices.push_back(v);
    }
  }
  r.euler_characteristic = r.num_referenced_vertices - r.num_edges + r.num_faces;

  std::vector<int> order(nv);
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int i) { return std::make_tuple(V(i, 0), V(i, 1), V(i, 2)); };
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return key(a) < key(b) || (key(a) == key(b) && a < b);
  });
  for (int i = 1; i < nv; ++i) {
    if (key(order[i]) == key(order[i - 1])) r.duplicate_vertices.push_back(order[i]);
  }
  std::sort(r.duplicate_vertices.begin(), r.duplicate_vertices.end());
  r.degenerate_faces = degenerate_faces(V, F);
  return r;
}

}  // namespace gg
