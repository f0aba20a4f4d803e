#include "gg/texture/texel_geometry.h"

#include <algorithm>
#include <cmath>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/geometry/vertex_normals.h"

namespace gg {

TexelGeometry compute_texel_geometry(const TriMesh& mesh, int size) {
  if (!mesh.has_uvs()) throw InvalidInputError("texture: the mesh has no UV coordinates");
  if (size < 1 || size > 16384) throw InvalidInputError("texture: atlas size must be in [1, 16384]");
  TexelGeometry g;
  g.size = size;
  const std::size_t n = std::size_t(size) * size;
  g.face.assign(n, -1);
  std::vector<Eigen::Vector3d> bary_all(n);

  // Scanline over each UV triangle in texel space: the texel centre is inside (or on an edge of)
  // the triangle. Faces are processed in order so the result is deterministic.
  for (int f = 0; f < mesh.F.rows(); ++f) {
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k) {
      const auto uv = mesh.UV.row(mesh.FUV(f, k));
      p[k] = {uv[0] * size, (1.0 - uv[1]) * size};
    }
    const double area = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    if (!(std::abs(area) > 1e-14)) continue;
    const double xmin = std::min({p[0].x(), p[1].x(), p[2].x()});
    const double xmax = std::max({p[0].x(), p[1].x(), p[2].x()});
    const double ymin = std::min({p[0].y(), p[1].y(), p[2].y()});
    const double ymax = std::max({p[0].y(), p[1].y(), p[2].y()});
    const int x0 = std::max(0, int(std::ceil(xmin - 0.5)));
    const int x1 = std::min(size - 1, int(std::floor(xmax - 0.5)));
    const int y0 = std::max(0, int(std::ceil(ymin - 0.5)));
    const int y1 = std::min(size - 1, int(std::floor(ymax - 0.5)));
    const double eps = 1e-9;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        auto edge = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
          return ((b - a).x() * (q - a).y() - (b - a).y() * (q - a).x()) / area;
        };
        const double w0 = edge(p[1], p[2]), w1 = edge(p[2], p[0]), w2 = edge(p[0], p[1]);
        if (w0 < -eps || w1 < -eps || w2 < -eps) continue;
        const std::size_t t = std::size_t(y) * size + x;
        g.face[t] = f;
        bary_all[t] = Eigen::Vector3d(w0, w1, w2) / (w0 + w1 + w2);
      }
    }
  }
  for (std::size_t t = 0; t < n; ++t)
    if (g.face[t] >= 0) g.texels.push_back(int(t));

  const MatX3d VN = vertex_normals(mesh.V, mesh.F);
  const int m = int(g.texels.size());
  g.point.resize(m, 3);
  g.normal.resize(m, 3);
  g.bary.resize(m, 3);
  parallel_for(std::size_t(m), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const int t = g.texels[k];
      const int f = g.face[t];
      const Eigen::Vector3d w = bary_all[t];
      Eigen::Vector3d P = Eigen::Vector3d::Zero(), N = Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c) {
        P += w[c] * mesh.V.row(mesh.F(f, c)).transpose();
        N += w[c] * VN.row(mesh.F(f, c)).transpose();
      }
      if (N.norm() < 1e-12) {
        const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), bb = mesh.V.row(mesh.F(f, 1)),
                              c = mesh.V.row(mesh.F(f, 2));
        N = (bb - a).cross(c - a);
      }
      g.point.row(k) = P.transpose();
      g.normal.row(k) = N.normalized().transpose();
      g.bary.row(k) = w.transpose();
    }
  });
  return g;
}

}  // namespace gg
