#include "gg/render/rasterize.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"

namespace gg {
namespace {

constexpr int kSubBits = 8;
constexpr std::int64_t kOne = std::int64_t{1} << kSubBits;
constexpr std::int64_t kHalf = kOne / 2;
constexpr double kGuardPixels = double(1 << 19);  // keeps fixed-point products inside int64
constexpr int kRowsPerChunk = 8;

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}
std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return -floor_div(-a, b); }

// Perspective-correct barycentrics of the pixel centre with NDC (nx, ny): the weights g with
// sum g = 1 and sum g_i (x_i - nx w_i) = sum g_i (y_i - ny w_i) = 0, i.e. g = (r0 x r1) / sum.
struct BaryEval {
  Eigen::Vector3d r0, r1, c, g;
  double s;
};
inline void eval_bary(const Eigen::Vector4d* p, double nx, double ny, BaryEval* e) {
  for (int i = 0; i < 3; ++i) {
    e->r0[i] = p[i][0] - nx * p[i][3];
    e->r1[i] = p[i][1] - ny * p[i][3];
  }
  e->c = e->r0.cross(e->r1);
  e->s = e->c.sum();
  e->g = e->c / e->s;
}

}  // namespace

void Rasterizer::rasterize(const Eigen::Ref<const MatX4d>& clip, const Eigen::Ref<const MatX3i>& F,
                           int width, int height, RasterOutput* out, bool barycentrics) {
  if (width < 1 || height < 1) throw InvalidInputError("rasterize: image size must be positive");
  const int nf = static_cast<int>(F.rows());
  setup_.resize(nf);
  const double W = width, H = height;

  // Per-vertex projection and snapping, shared by the (about six) faces around each vertex.
  const std::size_t nv = std::size_t(clip.rows());
  verts_.resize(nv);
  parallel_for(nv, [&](std::size_t b, std::size_t e) {
    for (std::size_t v = b; v < e; ++v) {
      VertexSetup& s = verts_[v];
      const auto p = clip.row(Eigen::Index(v));
      const double w = p[3];
      s.ok = (w > 0.0) && !(p[2] < -w);
      s.sx = (p[0] / w + 1.0) * 0.5 * W;
      s.sy = (1.0 - p[1] / w) * 0.5 * H;
      s.sz = p[2] / w;
      if (!(std::abs(s.sx) < kGuardPixels && std::abs(s.sy) < kGuardPixels)) s.ok = false;
      if (!s.ok) continue;
      s.X = std::llround(s.sx * kOne);
      s.Y = std::llround(s.sy * kOne);
    }
  }, 2048);

  parallel_for(nf, [&](std::size_t b, std::size_t e) {
    for (std::size_t fi = b; fi < e; ++fi) {
      TriSetup& t = setup_[fi];
      t.valid = false;
      const VertexSetup& q0 = verts_[F(fi, 0)];
      const VertexSetup& q1 = verts_[F(fi, 1)];
      const VertexSetup& q2 = verts_[F(fi, 2)];
      if (!(q0.ok && q1.ok && q2.ok)) continue;
      const double sx[3] = {q0.sx, q1.sx, q2.sx}, sy[3] = {q0.sy, q1.sy, q2.sy};
      const double sz[3] = {q0.sz, q1.sz, q2.sz};
      const std::int64_t X[3] = {q0.X, q1.X, q2.X}, Y[3] = {q0.Y, q1.Y, q2.Y};
      // Triangles whose box holds no pixel centre (most of a fine mesh in a small view) are
      // dropped before their edge set-up.
      const std::int64_t xmin = std::min({X[0], X[1], X[2]}), xmax = std::max({X[0], X[1], X[2]});
      const std::int64_t ymin = std::min({Y[0], Y[1], Y[2]}), ymax = std::max({Y[0], Y[1], Y[2]});
      t.x0 = int(std::max<std::int64_t>(0, ceil_div(xmin - kHalf, kOne)));
      t.x1 = int(std::min<std::int64_t>(width - 1, floor_div(xmax - kHalf, kOne)));
      t.y0 = int(std::max<std::int64_t>(0, ceil_div(ymin - kHalf, kOne)));
      t.y1 = int(std::min<std::int64_t>(height - 1, floor_div(ymax - kHalf, kOne)));
      if (t.x0 > t.x1 || t.y0 > t.y1) continue;
      std::int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
      if (area == 0) continue;
      int o[3] = {0, 1, 2};
      if (area < 0) std::swap(o[1], o[2]);
      // Edge k is opposite vertex o[k]: from o[k+1] to o[k+2].
      for (int k = 0; k < 3; ++k) {
        const int a = o[(k + 1) % 3], c = o[(k + 2) % 3];
        const std::int64_t dx = X[c] - X[a], dy = Y[c] - Y[a];
        // E(P) = dx (P.y - Y_a) - dy (P.x - X_a)
        t.A[o[k]] = -dy;
        t.B[o[k]] = dx;
        t.C[o[k]] = dy * X[a] - dx * Y[a];
        t.bias[o[k]] = (dy > 0 || (dy == 0 && dx < 0)) ? 1 : 0;
      }
      const double ux = sx[1] - sx[0], uy = sy[1] - sy[0], vx = sx[2] - sx[0], vy = sy[2] - sy[0];
      const double det = ux * vy - uy * vx;
      if (std::abs(det) > 1e-300) {
        const double dz1 = sz[1] - sz[0], dz2 = sz[2] - sz[0];
        t.za = (dz1 * vy - dz2 * uy) / det;
        t.zb = (dz2 * ux - dz1 * vx) / det;
      } else {
        t.za = t.zb = 0.0;
      }
      t.zc = sz[0] - t.za * sx[0] - t.zb * sy[0];
      t.valid = true;
    }
  }, 256);

  const int T = tile_size_;
  const int ntx = (width + T - 1) / T, nty = (height + T - 1) / T;
  bins_.resize(std::size_t(ntx) * nty);
  for (auto& b : bins_) b.clear();
  for (int fi = 0; fi < nf; ++fi) {
    const TriSetup& t = setup_[fi];
    if (!t.valid) continue;
    for (int ty = t.y0 / T; ty <= t.y1 / T; ++ty)
      for (int tx = t.x0 / T; tx <= t.x1 / T; ++tx) bins_[std::size_t(ty) * ntx + tx].push_back(fi);
  }

  out->width = width;
  out->height = height;
  const std::size_t np = std::size_t(width) * height;
  out->tri.assign(np, -1);
  out->depth.assign(np, std::numeric_limits<double>::infinity());
  out->bary.clear();

  parallel_for(bins_.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t bi = b; bi < e; ++bi) {
      const int tx = int(bi % ntx), ty = int(bi / ntx);
      const int px0 = tx * T, px1 = std::min(width, px0 + T) - 1;
      const int py0 = ty * T, py1 = std::min(height, py0 + T) - 1;
      for (int fi : bins_[bi]) {
        const TriSetup& t = setup_[fi];
        const int x0 = std::max(px0, t.x0), x1 = std::min(px1, t.x1);
        const int y0 = std::max(py0, t.y0), y1 = std::min(py1, t.y1);
        for (int y = y0; y <= y1; ++y) {
          const std::int64_t Py = std::int64_t(y) * kOne + kHalf;
          const std::int64_t Px0 = std::int64_t(x0) * kOne + kHalf;
          std::int64_t e0 = t.A[0] * Px0 + t.B[0] * Py + t.C[0] + t.bias[0] - 1;
          std::int64_t e1 = t.A[1] * Px0 + t.B[1] * Py + t.C[1] + t.bias[1] - 1;
          std::int64_t e2 = t.A[2] * Px0 + t.B[2] * Py + t.C[2] + t.bias[2] - 1;
          const std::int64_t s0 = t.A[0] * kOne, s1 = t.A[1] * kOne, s2 = t.A[2] * kOne;
          const double zrow = t.zb * (y + 0.5) + t.zc;
          std::size_t pix = std::size_t(y) * width + x0;
          for (int x = x0; x <= x1; ++x, ++pix, e0 += s0, e1 += s1, e2 += s2) {
            if ((e0 | e1 | e2) < 0) continue;  // all must be >= 0
            const double z = zrow + t.za * (x + 0.5);
            if (z < -1.0 || z > 1.0 || !(z < out->depth[pix])) continue;
            out->depth[pix] = z;
            out->tri[pix] = fi;
          }
        }
      }
    }
  }, 1);

  if (!barycentrics) return;
  // Barycentrics of the winners only.
  out->bary.resize(2 * np);
  parallel_for(height, [&](std::size_t b, std::size_t e) {
    BaryEval be;
    Eigen::Vector4d p[3];
    for (std::size_t y = b; y < e; ++y) {
      const double ny = 1.0 - (double(y) + 0.5) * 2.0 / H;
      for (int x = 0; x < width; ++x) {
        const std::size_t pix = y * width + x;
        const int fi = out->tri[pix];
        if (fi < 0) {
          out->bary[2 * pix] = out->bary[2 * pix + 1] = 0.0;
          continue;
        }
        for (int k = 0; k < 3; ++k) p[k] = clip.row(F(fi, k)).transpose();
        eval_bary(p, (x + 0.5) * 2.0 / W - 1.0, ny, &be);
        out->bary[2 * pix] = be.g[0];
        out->bary[2 * pix + 1] = be.g[1];
      }
    }
  }, 4);
}

void Rasterizer::rasterize_backward(const Eigen::Ref<const MatX4d>& clip,
                                    const Eigen::Ref<const MatX3i>& F, const RasterOutput& rast,
                                    const std::vector<double>& d_bary,
                                    const std::vector<double>& d_depth, MatX4d* d_clip) {
  const int width = rast.width, height = rast.height;
  const double W = width, H = height;
  const bool has_depth = !d_depth.empty();
  const std::size_t nchunks = num_chunks(height, kRowsPerChunk);
  scatter_.reset(nchunks);
  parallel_chunks(height, kRowsPerChunk, [&](std::size_t chunk, std::size_t b, std::size_t e) {
    BaryEval be;
    Eigen::Vector4d p[3];
    for (std::size_t y = b; y < e; ++y) {
      const double ny = 1.0 - (double(y) + 0.5) * 2.0 / H;
      for (int x = 0; x < width; ++x) {
        const std::size_t pix = y * width + x;
        const int fi = rast.tri[pix];
        if (fi < 0) continue;
        const double gu = d_bary[2 * pix], gv = d_bary[2 * pix + 1];
        const double gd = has_depth ? d_depth[pix] : 0.0;
        if (gu == 0.0 && gv == 0.0 && gd == 0.0) continue;
        for (int k = 0; k < 3; ++k) p[k] = clip.row(F(fi, k)).transpose();
        const double nx = (x + 0.5) * 2.0 / W - 1.0;
        eval_bary(p, nx, ny, &be);
        Eigen::Vector3d g(gu, gv, 0.0);
        std::array<double, 4> out[3] = {};
        if (gd != 0.0) {
          double zt = 0, wt = 0;
          for (int k = 0; k < 3; ++k) {
            zt += be.g[k] * p[k][2];
            wt += be.g[k] * p[k][3];
          }
          const double d = zt / wt;
          for (int k = 0; k < 3; ++k) {
            out[k][2] += gd * be.g[k] / wt;
            out[k][3] += -gd * d * be.g[k] / wt;
            g[k] += gd * (p[k][2] - d * p[k][3]) / wt;
          }
        }
        const Eigen::Vector3d gc = (g.array() - g.dot(be.g)).matrix() / be.s;
        const Eigen::Vector3d dr0 = be.r1.cross(gc), dr1 = gc.cross(be.r0);
        for (int k = 0; k < 3; ++k) {
          out[k][0] += dr0[k];
          out[k][1] += dr1[k];
          out[k][3] += -nx * dr0[k] - ny * dr1[k];
          scatter_.add(chunk, F(fi, k), out[k]);
        }
      }
    }
  });
  scatter_.merge([&](int v, const std::array<double, 4>& g) {
    for (int c = 0; c < 4; ++c) (*d_clip)(v, c) += g[c];
  });
}

}  // namespace gg
