#include "gg/templates/sew_pattern.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <queue>
#include <set>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/mesh/connectivity.h"
#include "gg/mesh/seam_rolloff.h"
#include "gg/mesh/topology.h"

namespace gg::templates {
namespace {

using P2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Vertices of edge e of a meshed panel, from its start corner to its end corner.
std::vector<int> edge_vertices(const PanelMesh& m, int e, int num_edges) {
  std::vector<int> out;
  const int nb = m.num_outline();
  for (int i = 0; i < nb; ++i)
    if (m.outline_edge[i] == e) out.push_back(i);
  const int next = (e + 1) % num_edges;
  for (int i = 0; i < nb; ++i)
    if (m.outline_edge[i] == next && m.outline_u[i] == 0.0) {
      out.push_back(i);
      break;
    }
  return out;
}

// Shelf packing of boxes (w, h) at scale s into the unit square with `gap` around each; returns
// false when they do not fit. Boxes are taken tallest first.
bool shelf_pack(const std::vector<P2>& size, double s, double gap, std::vector<P2>& offset) {
  std::vector<int> order(size.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return size[a].y() > size[b].y(); });
  offset.assign(size.size(), P2::Zero());
  double x = gap, y = gap, shelf = 0;
  for (int i : order) {
    const double w = size[i].x() * s, h = size[i].y() * s;
    if (x + w + gap > 1.0 && x > gap) {
      y += shelf + gap;
      x = gap;
      shelf = 0;
    }
    if (x + w + gap > 1.0 || y + h + gap > 1.0) return false;
    offset[i] = P2(x, y);
    x += w + gap;
    shelf = std::max(shelf, h);
  }
  return true;
}

}  // namespace

SewnGarment sew_pattern(const Pattern& pat, const SewOptions& opt) {
  validate_pattern(pat, "pattern '" + pat.name + "'");
  const double h = opt.mesh.particle_distance;
  if (!(h >= 0.5 && h <= 10))
    throw InvalidInputError(fmt::format("particle distance {} cm is outside [0.5, 10] cm", h));
  const int np = static_cast<int>(pat.panels.size());
  // Partner of every stitched edge.
  std::vector<std::vector<int>> stitch_of(np);
  for (int p = 0; p < np; ++p) stitch_of[p].assign(pat.panels[p].edges.size(), -1);
  for (int s = 0; s < int(pat.stitches.size()); ++s) {
    stitch_of[pat.stitches[s].a.panel][pat.stitches[s].a.edge] = s;
    stitch_of[pat.stitches[s].b.panel][pat.stitches[s].b.edge] = s;
  }
  // Outline fractions: stitched pairs share one count (the longer edge's).
  std::vector<std::vector<std::vector<double>>> edge_u(np);
  for (int p = 0; p < np; ++p) {
    const Panel& panel = pat.panels[p];
    edge_u[p].resize(panel.edges.size());
    for (int e = 0; e < int(panel.edges.size()); ++e) {
      double len = edge_length(panel, e);
      if (const int s = stitch_of[p][e]; s >= 0) {
        const Stitch& st = pat.stitches[s];
        len = std::max(edge_length(pat.panels[st.a.panel], st.a.edge), edge_length(pat.panels[st.b.panel], st.b.edge));
      }
      const int n = std::max(1, static_cast<int>(std::lround(len / h)));
      for (int k = 0; k < n; ++k) edge_u[p][e].push_back(double(k) / n);
    }
  }
  std::vector<PanelMesh> meshes(np);
  for (int p = 0; p < np; ++p) {
    std::vector<char> stitched(pat.panels[p].edges.size());
    for (std::size_t e = 0; e < stitched.size(); ++e) stitched[e] = stitch_of[p][e] >= 0;
    meshes[p] = mesh_panel(pat.panels[p], edge_u[p], stitched, opt.mesh);
  }
  // Global numbering and merging of stitched vertices.
  std::vector<int> offset(np + 1, 0);
  for (int p = 0; p < np; ++p) offset[p + 1] = offset[p] + static_cast<int>(meshes[p].P.rows());
  UnionFind uf(offset[np]);
  for (const Stitch& st : pat.stitches) {
    const auto va = edge_vertices(meshes[st.a.panel], st.a.edge, int(pat.panels[st.a.panel].edges.size()));
    const auto vb = edge_vertices(meshes[st.b.panel], st.b.edge, int(pat.panels[st.b.panel].edges.size()));
    if (va.size() != vb.size())
      throw TopologyError(fmt::format("pattern '{}': stitched edges got {} and {} vertices", pat.name, va.size(), vb.size()));
    const int n = static_cast<int>(va.size());
    for (int k = 0; k < n; ++k)
      uf.unite(offset[st.a.panel] + va[k], offset[st.b.panel] + vb[st.same_direction ? k : n - 1 - k]);
  }
  std::vector<int> id(offset[np], -1);
  int nv = 0;
  for (int g = 0; g < offset[np]; ++g)
    if (uf.find(g) == g) id[g] = nv++;
  for (int g = 0; g < offset[np]; ++g) id[g] = id[uf.find(g)];
  // Flat placement (cm) and panel normals.
  std::vector<V3> normal(np);
  MatX3d flat = MatX3d::Zero(nv, 3);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(nv);
  SewnGarment out;
  out.vertex_panels.assign(nv, {});
  for (int p = 0; p < np; ++p) {
    const Eigen::Matrix3d R = pat.panels[p].placement.rotation();
    normal[p] = R.col(2);
    for (Eigen::Index i = 0; i < meshes[p].P.rows(); ++i) {
      const int v = id[offset[p] + i];
      flat.row(v) += (R * V3(meshes[p].P(i, 0), meshes[p].P(i, 1), 0) + pat.panels[p].placement.translation).transpose();
      count(v) += 1;
      auto& vp = out.vertex_panels[v];
      if (std::find(vp.begin(), vp.end(), p) == vp.end()) vp.push_back(p);
    }
  }
  for (int v = 0; v < nv; ++v) flat.row(v) /= count(v);
  TriMesh& m = out.mesh;
  int nf = 0;
  for (const auto& pm : meshes) nf += static_cast<int>(pm.F.rows());
  m.F.resize(nf, 3);
  m.FUV.resize(nf, 3);
  m.face_group.resize(nf);
  for (int p = 0, f = 0; p < np; ++p) {
    for (Eigen::Index t = 0; t < meshes[p].F.rows(); ++t, ++f) {
      for (int k = 0; k < 3; ++k) {
        m.F(f, k) = id[offset[p] + meshes[p].F(t, k)];
        m.FUV(f, k) = offset[p] + meshes[p].F(t, k);
      }
      m.face_group(f) = p;
    }
    m.group_names.push_back(pat.panels[p].name);
  }
  {
    const Connectivity topo = build_connectivity(m.F, nv);
    for (int e = 0; e < topo.num_edges(); ++e)
      if (topo.num_edge_faces(e) > 2)
        throw TopologyError(fmt::format("pattern '{}': the stitched mesh has an edge with {} faces",
                                        pat.name, topo.num_edge_faces(e)));
  }
  // Layer seams: vertices shared by panels whose outsides face different ways.
  std::vector<char> seam(nv, 0);
  for (int v = 0; v < nv; ++v) {
    const auto& vp = out.vertex_panels[v];
    for (std::size_t a = 0; a < vp.size(); ++a)
      for (std::size_t b = a + 1; b < vp.size(); ++b)
        if (normal[vp[a]].dot(normal[vp[b]]) < 0.5) seam[v] = 1;
  }
  // Nearest seam vertex by Dijkstra over the mesh edges, then the nearest point on the seam
  // segments around it.
  std::vector<std::vector<int>> nbr(nv);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      nbr[a].push_back(b);
      nbr[b].push_back(a);
    }
  for (auto& n : nbr) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  std::vector<double> dist(nv, 1e300);
  std::vector<int> src(nv, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (int v = 0; v < nv; ++v)
    if (seam[v]) dist[v] = 0, src[v] = v, queue.push({0.0, v});
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (int u : nbr[v]) {
      const double nd = d + (flat.row(u) - flat.row(v)).norm();
      if (nd < dist[u]) dist[u] = nd, src[u] = src[v], queue.push({nd, u});
    }
  }
  const RestShapeOptions& r = opt.rest;
  MatX3d X = flat;
  for (int v = 0; v < nv; ++v) {
    if (seam[v] || src[v] < 0) continue;
    const V3 p = flat.row(v).transpose();
    const int s = src[v];
    V3 q = flat.row(s).transpose();
    double d = (p - q).norm();
    for (int u : nbr[s]) {
      if (!seam[u]) continue;
      const V3 a = flat.row(s).transpose(), b = flat.row(u).transpose();
      const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      const V3 cq = a + t * (b - a);
      if ((p - cq).norm() < d) d = (p - cq).norm(), q = cq;
    }
    V3 n = V3::Zero();
    for (int pp : out.vertex_panels[v]) n += normal[pp];
    n.normalize();
    V3 dir = p - q;
    dir -= dir.dot(n) * n;
    if (dir.norm() > 1e-12) dir.normalize();
    const SeamOffset off = seam_offset(d, {r.roll, r.bulge, r.spread}, h);
    X.row(v) = (q + dir * off.along + n * off.out).transpose();
  }
  m.V = X / 100.0;  // metres
  // UV islands, one per panel, at one scale.
  std::vector<P2> size(np), lo2(np);
  for (int p = 0; p < np; ++p) {
    lo2[p] = meshes[p].P.colwise().minCoeff().transpose();
    size[p] = meshes[p].P.colwise().maxCoeff().transpose() - lo2[p];
  }
  double a = 0, b = 1.0;
  std::vector<P2> placed;
  while (shelf_pack(size, b, opt.uv_gap, placed)) b *= 2;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (a + b);
    (shelf_pack(size, mid, opt.uv_gap, placed) ? a : b) = mid;
  }
  if (!shelf_pack(size, a, opt.uv_gap, placed)) throw TopologyError("UV packing failed");
  out.uv_scale = a;
  m.UV.resize(offset[np], 2);
  for (int p = 0; p < np; ++p)
    for (Eigen::Index i = 0; i < meshes[p].P.rows(); ++i)
      m.UV.row(offset[p] + i) = (placed[p] + a * (meshes[p].P.row(i).transpose() - lo2[p])).transpose();
  m.V = relax_garment(m, a, opt.relax);
  // Centred on the Y axis, lowest point at y = 0.
  const V3 lo = m.V.colwise().minCoeff().transpose(), hi = m.V.colwise().maxCoeff().transpose();
  const V3 shift(-0.5 * (lo.x() + hi.x()), -lo.y(), -0.5 * (lo.z() + hi.z()));
  m.V.rowwise() += shift.transpose();
  return out;
}

}  // namespace gg::templates
