#include "gg/mesh/primitives.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "gg/core/errors.h"
#include "gg/mesh/boundary_loops.h"

namespace gg {
namespace {

// Builds a mesh whose UVs share the position indices.
TriMesh with_shared_uvs(MatX3d V, MatX3i F, MatX2d UV) {
  TriMesh m;
  m.V = std::move(V);
  m.F = std::move(F);
  m.FUV = m.F;
  m.UV = std::move(UV);
  return m;
}

// Faces of a closed surface of `rings` latitude rings of `segments` vertices each (ring j, vertex
// i at index first + j * segments + i), closed by fans to a south pole below ring 0 and a north
// pole above the last ring; counter-clockwise seen from outside.
MatX3i capped_ring_faces(int rings, int segments, int first, int south, int north) {
  std::vector<Eigen::Vector3i> faces;
  auto at = [&](int j, int i) { return first + j * segments + (i % segments); };
  for (int i = 0; i < segments; ++i) faces.emplace_back(south, at(0, i + 1), at(0, i));
  for (int j = 0; j + 1 < rings; ++j) {
    for (int i = 0; i < segments; ++i) {
      faces.emplace_back(at(j, i), at(j, i + 1), at(j + 1, i + 1));
      faces.emplace_back(at(j, i), at(j + 1, i + 1), at(j + 1, i));
    }
  }
  for (int i = 0; i < segments; ++i) faces.emplace_back(at(rings - 1, i), at(rings - 1, i + 1), north);
  MatX3i F(Eigen::Index(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) F.row(Eigen::Index(f)) = faces[f].transpose();
  return F;
}

}  // namespace

TriMesh make_grid(double w, double h, int nx, int ny) {
  if (nx < 1 || ny < 1) throw InvalidInputError("make_grid: need at least one cell");
  MatX3d V((nx + 1) * (ny + 1), 3);
  MatX2d UV(V.rows(), 2);
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const int k = j * (nx + 1) + i;
      const double u = double(i) / nx, v = double(j) / ny;
      V.row(k) << (u - 0.5) * w, (v - 0.5) * h, 0.0;
      UV.row(k) << u, v;
    }
  }
  MatX3i F(2 * nx * ny, 3);
  int f = 0;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      // Alternate the diagonal so the mesh has no preferred direction.
      if ((i + j) % 2 == 0) {
        F.row(f++) << a, b, d;
        F.row(f++) << a, d, c;
      } else {
        F.row(f++) << a, b, c;
        F.row(f++) << b, d, c;
      }
    }
  }
  return with_shared_uvs(std::move(V), std::move(F), std::move(UV));
}

TriMesh make_plane_with_hole(double size, double hole, int n) {
  TriMesh g = make_grid(size, size, n, n);
  const double cell = size / n;
  const double half = 0.5 * hole;
  // Keep the faces whose centroid is outside the hole square, then drop unreferenced vertices.
  std::vector<int> keep;
  for (int f = 0; f < g.num_faces(); ++f) {
    Eigen::RowVector3d c = (g.V.row(g.F(f, 0)) + g.V.row(g.F(f, 1)) + g.V.row(g.F(f, 2))) / 3.0;
    if (std::abs(c.x()) > half - 1e-9 * cell || std::abs(c.y()) > half - 1e-9 * cell) {
      keep.push_back(f);
    }
  }
  std::vector<int> remap(g.num_vertices(), -1);
  int nv = 0;
  MatX3i F(keep.size(), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      int& r = remap[g.F(keep[i], k)];
      if (r < 0) r = nv++;
      F(i, k) = r;
    }
  }
  MatX3d V(nv, 3);
  MatX2d UV(nv, 2);
  for (int v = 0; v < g.num_vertices(); ++v) {
    if (remap[v] >= 0) {
      V.row(remap[v]) = g.V.row(v);
      UV.row(remap[v]) = g.UV.row(v);
    }
  }
  return with_shared_uvs(std::move(V), std::move(F), std::move(UV));
}

TriMesh make_tube(double r, double h, int segments, int rings) {
  if (segments < 3 || rings < 1) throw InvalidInputError("make_tube: need >= 3 segments, >= 1 ring");
  // Positions wrap around; UVs get an extra seam column.
  MatX3d V(segments * (rings + 1), 3);
  MatX2d UV((segments + 1) * (rings + 1), 2);
  for (int j = 0; j <= rings; ++j) {
    const double y = -0.5 * h + h * j / rings;
    for (int i = 0; i <= segments; ++i) {
      const double t = 2.0 * std::numbers::pi * i / segments;
      if (i < segments) V.row(j * segments + i) << r * std::sin(t), y, r * std::cos(t);
      UV.row(j * (segments + 1) + i) << double(i) / segments, double(j) / rings;
    }
  }
  TriMesh m;
  m.V = std::move(V);
  m.UV = std::move(UV);
  m.F.resize(2 * segments * rings, 3);
  m.FUV.resize(m.F.rows(), 3);
  int f = 0;
  for (int j = 0; j < rings; ++j) {
    for (int i = 0; i < segments; ++i) {
      const int i1 = (i + 1) % segments;
      const int a = j * segments + i, b = j * segments + i1;
      const int c = a + segments, d = b + segments;
      const int ua = j * (segments + 1) + i, ub = ua + 1, uc = ua + segments + 1, ud = uc + 1;
      // Outward facing (normal away from the Y axis).
      m.F.row(f) << a, b, d;
      m.FUV.row(f++) << ua, ub, ud;
      m.F.row(f) << a, d, c;
      m.FUV.row(f++) << ua, ud, uc;
    }
  }
  return m;
}

TriMesh make_sphere(double r, int segments, int rings) {
  if (segments < 3 || rings < 2) throw InvalidInputError("make_sphere: too few segments/rings");
  // Vertex 0 = south pole, last = north pole, rings-1 latitude circles in between.
  const int nlat = rings - 1;
  MatX3d V(2 + nlat * segments, 3);
  V.row(0) << 0, -r, 0;
  for (int j = 0; j < nlat; ++j) {
    const double phi = std::numbers::pi * (j + 1) / rings - 0.5 * std::numbers::pi;
    for (int i = 0; i < segments; ++i) {
      const double t = 2.0 * std::numbers::pi * i / segments;
      V.row(1 + j * segments + i) << r * std::cos(phi) * std::sin(t), r * std::sin(phi),
          r * std::cos(phi) * std::cos(t);
    }
  }
  const int north = 1 + nlat * segments;
  V.row(north) << 0, r, 0;
  TriMesh m;
  m.V = std::move(V);
  m.F = capped_ring_faces(nlat, segments, 1, 0, north);
  // Spherical UVs per corner with a seam at the wrap-around.
  m.UV.resize(m.F.rows() * 3, 2);
  m.FUV.resize(m.F.rows(), 3);
  for (int f = 0; f < m.num_faces(); ++f) {
    double us[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector3d p = m.V.row(m.F(f, k)) / r;
      us[k] = (std::atan2(p.x(), p.z()) / (2.0 * std::numbers::pi)) + 0.5;
    }
    for (int k = 0; k < 3; ++k) {
      // Unwrap corners across the seam so a face never spans the whole texture.
      double u = us[k];
      if (std::abs(u - us[0]) > 0.5) u += (u < us[0]) ? 1.0 : -1.0;
      const Eigen::RowVector3d p = m.V.row(m.F(f, k)) / r;
      m.UV.row(3 * f + k) << u, std::asin(std::clamp(p.y(), -1.0, 1.0)) / std::numbers::pi + 0.5;
      m.FUV(f, k) = 3 * f + k;
    }
  }
  return m;
}

TriMesh make_icosphere(double r, int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> P = {{-1, t, 0}, {1, t, 0},  {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t},  {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> T = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : P) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      P.push_back((P[a] + P[b]).normalized());
      mid.emplace(key, int(P.size()) - 1);
      return int(P.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(T.size() * 4);
    for (const auto& tri : T) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                c = midpoint(tri[2], tri[0]);
      next.emplace_back(tri[0], a, c);
      next.emplace_back(tri[1], b, a);
      next.emplace_back(tri[2], c, b);
      next.emplace_back(a, b, c);
    }
    T = std::move(next);
  }
  TriMesh m;
  m.V.resize(P.size(), 3);
  for (std::size_t i = 0; i < P.size(); ++i) m.V.row(i) = r * P[i].transpose();
  m.F.resize(T.size(), 3);
  for (std::size_t i = 0; i < T.size(); ++i) m.F.row(i) = T[i].transpose();
  return m;
}

}  // namespace gg

namespace gg {

TriMesh make_loft(const std::vector<LoftSection>& sections, int segments, int subdivisions) {
  if (sections.size() < 2 || segments < 3 || subdivisions < 1) {
    throw InvalidInputError("make_loft: need >= 2 sections, >= 3 segments, >= 1 subdivision");
  }
  // Interpolated rings, then the two poles.
  std::vector<LoftSection> rings;
  for (std::size_t s = 0; s + 1 < sections.size(); ++s) {
    for (int k = 0; k < subdivisions; ++k) {
      const double u = double(k) / subdivisions;
      const LoftSection& a = sections[s];
      const LoftSection& b = sections[s + 1];
      rings.push_back({a.y + u * (b.y - a.y), a.rx + u * (b.rx - a.rx), a.rz + u * (b.rz - a.rz)});
    }
  }
  rings.push_back(sections.back());
  const int nr = int(rings.size());
  MatX3d V(nr * segments + 2, 3);
  for (int j = 0; j < nr; ++j) {
    for (int i = 0; i < segments; ++i) {
      const double t = 2.0 * std::numbers::pi * i / segments;
      V.row(j * segments + i) << rings[j].rx * std::sin(t), rings[j].y, rings[j].rz * std::cos(t);
    }
  }
  const double gap = (rings.back().y - rings.front().y) / (nr - 1);
  const int south = nr * segments, north = south + 1;
  V.row(south) << 0, rings.front().y - 0.5 * gap, 0;
  V.row(north) << 0, rings.back().y + 0.5 * gap, 0;
  TriMesh m;
  m.V = std::move(V);
  m.F = capped_ring_faces(nr, segments, 0, south, north);
  return m;
}

}  // namespace gg

namespace gg {

TriMesh close_openings(const TriMesh& m) {
  const std::vector<BoundaryLoop> loops = boundary_loops(m.V, m.F);
  Eigen::Index nv = m.V.rows(), nf = m.F.rows();
  Eigen::Index extra_f = 0;
  for (const BoundaryLoop& l : loops) extra_f += Eigen::Index(l.vertices.size());
  TriMesh out;
  out.V.resize(nv + Eigen::Index(loops.size()), 3);
  out.V.topRows(nv) = m.V;
  out.F.resize(nf + extra_f, 3);
  out.F.topRows(nf) = m.F;
  for (const BoundaryLoop& l : loops) {
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    for (int v : l.vertices) c += m.V.row(v);
    out.V.row(nv) = c / double(l.vertices.size());
    const std::size_t n = l.vertices.size();
    for (std::size_t i = 0; i < n; ++i) {
      // The loop runs the way its faces traverse the boundary, so the cap runs it backwards.
      out.F.row(nf++) << l.vertices[(i + 1) % n], l.vertices[i], int(nv);
    }
    ++nv;
  }
  return out;
}

}  // namespace gg
