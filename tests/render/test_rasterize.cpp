#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "gg/core/parallel.h"
#include "gg/core/rng.h"
#include "gg/mesh/primitives.h"
#include "gg/render/antialias.h"
#include "gg/render/camera.h"
#include "gg/render/interpolate.h"
#include "gg/render/rasterize.h"

namespace gg {
namespace {

TEST(Camera, OrthographicPlacesKnownPointAtKnownPixel) {
  const Camera cam = make_orthographic_camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 1.2, 200, 100);
  // Visible: x in [-2.4, 2.4], y in [-1.2, 1.2]; depth does not matter.
  const Eigen::Vector2d p = cam.project_to_pixel({0.6, 0.3, -0.7});
  EXPECT_NEAR(p.x(), (0.6 / 2.4 + 1.0) * 100.0, 1e-9);
  EXPECT_NEAR(p.y(), (1.0 - 0.3 / 1.2) * 50.0, 1e-9);
}

TEST(Camera, PerspectivePlacesKnownPointAtKnownPixel) {
  const Camera cam = make_perspective_camera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 60.0, 128, 128);
  const double t = std::tan(30.0 * M_PI / 180.0);
  // A point at depth 3 (z = 1) and height 0.5: NDC y = 0.5 / (3 t).
  const Eigen::Vector2d p = cam.project_to_pixel({-0.25, 0.5, 1.0});
  EXPECT_NEAR(p.x(), (1.0 - 0.25 / (3 * t)) * 64.0, 1e-9);
  EXPECT_NEAR(p.y(), (1.0 - 0.5 / (3 * t)) * 64.0, 1e-9);
  EXPECT_NEAR(cam.project_to_pixel({0, 0, 0}).x(), 64.0, 1e-12);
  // A camera on +X looking at the origin sees +Z on its left.
  const Camera side = make_perspective_camera({4, 0, 0}, {0, 0, 0}, {0, 1, 0}, 60.0, 128, 128);
  EXPECT_LT(side.project_to_pixel({0, 0, 1}).x(), 64.0);
  EXPECT_LT(side.project_to_pixel({0, 1, 0}).y(), 64.0);
}

TEST(Camera, RasterizedPixelMatchesProjection) {
  for (int ortho = 0; ortho < 2; ++ortho) {
    const Camera cam =
        ortho ? make_orthographic_camera({0.3, 0.2, 5}, {0, 0, 0}, {0, 1, 0}, 1.0, 96, 64)
              : make_perspective_camera({0.3, 0.2, 4}, {0, 0, 0}, {0, 1, 0}, 45.0, 96, 64);
    const Eigen::Vector3d q(0.31, -0.17, 0.2);
    // A small triangle around q (inradius about 2 pixels) in a plane tilted toward the camera.
    MatX3d V(3, 3);
    V << q.x() - 0.1, q.y() - 0.06, q.z() + 0.02, q.x() + 0.1, q.y() - 0.06, q.z() - 0.03, q.x(),
        q.y() + 0.1, q.z() + 0.01;
    MatX3i F(1, 3);
    F << 0, 1, 2;
    Rasterizer r;
    RasterOutput out;
    r.rasterize(clip_positions(V, cam), F, cam.width, cam.height, &out);
    const Eigen::Vector2d pq = cam.project_to_pixel(q);
    const int px = int(pq.x()), py = int(pq.y());
    const std::size_t pix = std::size_t(py) * cam.width + px;
    ASSERT_EQ(out.tri[pix], 0) << "ortho=" << ortho;
    // The perspective-correct barycentrics give the 3D point seen at the pixel centre.
    const double u = out.bary[2 * pix], v = out.bary[2 * pix + 1];
    const Eigen::Vector3d x = u * V.row(0) + v * V.row(1) + (1 - u - v) * V.row(2);
    const Eigen::Vector2d px_x = cam.project_to_pixel(x);
    EXPECT_NEAR(px_x.x(), px + 0.5, 1e-9);
    EXPECT_NEAR(px_x.y(), py + 0.5, 1e-9);
    const Eigen::Vector4d c = cam.view_projection() * x.homogeneous();
    EXPECT_NEAR(out.depth[pix], c.z() / c.w(), 1e-9);
  }
}

TEST(Camera, SamplerRespectsRanges) {
  Rng rng(7);
  CameraSamplerOptions o;
  const auto cams = sample_cameras(rng, 200, o);
  ASSERT_EQ(cams.size(), 200u);
  double mean_abs_el = 0.0;
  for (const Camera& c : cams) {
    const double r = c.eye.norm();
    EXPECT_GE(r, o.radius_min - 1e-9);
    EXPECT_LE(r, o.radius_max + 1e-9);
    EXPECT_GE(c.fov_y_deg, o.fov_min_deg);
    EXPECT_LE(c.fov_y_deg, o.fov_max_deg);
    const double el = std::asin(c.eye.y() / r) * 180.0 / M_PI;
    EXPECT_LE(std::abs(el), o.elevation_max_deg + 1e-9);
    mean_abs_el += std::abs(el) / cams.size();
  }
  EXPECT_LT(mean_abs_el, 25.0);  // biased toward the horizon
  const auto tt = turntable_cameras(4);
  EXPECT_NEAR(tt[0].eye.x(), 0.0, 1e-12);
  EXPECT_GT(tt[0].eye.z(), 0.0);  // view 0 looks at the front
  EXPECT_GT(tt[1].eye.x(), 0.0);
}

// Per-pixel count of triangles covering the centre, rasterising every triangle on its own.
std::vector<int> coverage_counts(const MatX4d& clip, const MatX3i& F, int W, int H) {
  std::vector<int> count(W * H, 0);
  Rasterizer r;
  RasterOutput out;
  for (int f = 0; f < F.rows(); ++f) {
    MatX3i one = F.row(f);
    r.rasterize(clip, one, W, H, &out);
    for (int p = 0; p < W * H; ++p) count[p] += out.tri[p] >= 0;
  }
  return count;
}

TEST(Rasterize, SheetIsCoveredExactlyOnceUnderJitter) {
  // A jittered grid seen head-on: every pixel centre inside goes to exactly one triangle, also
  // when the camera moves by sub-pixel amounts and vertices sit exactly on pixel centres.
  TriMesh g = make_grid(1.0, 1.0, 6, 6);
  Rng rng(3);
  for (int i = 0; i < g.V.rows(); ++i) {
    const double x = g.V(i, 0), y = g.V(i, 1);
    if (std::abs(std::abs(x) - 0.5) > 1e-9 && std::abs(std::abs(y) - 0.5) > 1e-9) {
      g.V(i, 0) += rng.uniform(-0.05, 0.05);
      g.V(i, 1) += rng.uniform(-0.05, 0.05);
    }
  }
  const int W = 48, H = 48;
  for (int trial = 0; trial < 12; ++trial) {
    // Trial 0: the camera puts grid vertices exactly on pixel centres (ties everywhere).
    const double jx = trial == 0 ? 0.5 / W * 2.4 : rng.uniform(-0.05, 0.05);
    const double jy = trial == 0 ? 0.5 / H * 2.4 : rng.uniform(-0.05, 0.05);
    const Camera cam = make_orthographic_camera({jx, jy, 3}, {jx, jy, 0}, {0, 1, 0}, 1.2 * 1.0,
                                                W, H);
    MatX3d V = g.V;
    if (trial == 0) V.leftCols(2) = (V.leftCols(2) * 2.4 * 8).array().round() / (2.4 * 8);
    const MatX4d clip = clip_positions(V, cam);
    const auto count = coverage_counts(clip, g.F, W, H);
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        // World position of the pixel centre.
        const double wx = jx + ((x + 0.5) / W * 2 - 1) * 1.2, wy = jy + (1 - (y + 0.5) / H * 2) * 1.2;
        const int c = count[y * W + x];
        EXPECT_LE(c, 1) << "pixel " << x << "," << y << " trial " << trial;
        if (std::abs(wx) < 0.5 - 1e-6 && std::abs(wy) < 0.5 - 1e-6) {
          EXPECT_EQ(c, 1) << "pixel " << x << "," << y << " trial " << trial;
        }
      }
    }
  }
}

// Background pixels not reachable from the image border through background: holes.
int count_holes(const RasterOutput& out) {
  const int W = out.width, H = out.height;
  std::vector<char> seen(W * H, 0);
  std::vector<int> stack;
  for (int x = 0; x < W; ++x) stack.insert(stack.end(), {x, (H - 1) * W + x});
  for (int y = 0; y < H; ++y) stack.insert(stack.end(), {y * W, y * W + W - 1});
  while (!stack.empty()) {
    const int p = stack.back();
    stack.pop_back();
    if (seen[p] || out.tri[p] >= 0) continue;
    seen[p] = 1;
    const int x = p % W, y = p / W;
    if (x > 0) stack.push_back(p - 1);
    if (x + 1 < W) stack.push_back(p + 1);
    if (y > 0) stack.push_back(p - W);
    if (y + 1 < H) stack.push_back(p + W);
  }
  int holes = 0;
  for (int p = 0; p < W * H; ++p) holes += out.tri[p] < 0 && !seen[p];
  return holes;
}

TEST(Rasterize, ClosedMeshHasNoHolesUnderJitter) {
  const TriMesh sphere = make_icosphere(0.8, 3);
  Rng rng(11);
  Rasterizer r;
  RasterOutput out;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Vector3d j(rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), 0.0);
    const Camera cam = trial % 2 ? make_perspective_camera(Eigen::Vector3d(0, 0, 3) + j, j,
                                                           {0, 1, 0}, 40.0, 97, 83)
                                 : make_orthographic_camera(Eigen::Vector3d(0, 0, 3) + j, j,
                                                            {0, 1, 0}, 1.0, 97, 83);
    r.rasterize(clip_positions(sphere.V, cam), sphere.F, cam.width, cam.height, &out);
    int covered = 0;
    for (int t : out.tri) covered += t >= 0;
    EXPECT_GT(covered, 2000);
    EXPECT_EQ(count_holes(out), 0) << "trial " << trial;
  }
}

TEST(Rasterize, DepthPicksTheFrontSurface) {
  const TriMesh sphere = make_icosphere(0.8, 2);
  const Camera cam = make_perspective_camera({0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 40.0, 64, 64);
  Rasterizer r;
  RasterOutput out;
  r.rasterize(clip_positions(sphere.V, cam), sphere.F, 64, 64, &out);
  const int f = out.tri[32 * 64 + 32];
  ASSERT_GE(f, 0);
  for (int k = 0; k < 3; ++k) EXPECT_GT(sphere.V(sphere.F(f, k), 2), 0.5);
  const double u = out.bary[2 * (32 * 64 + 32)], v = out.bary[2 * (32 * 64 + 32) + 1];
  EXPECT_GE(u, 0.0);
  EXPECT_GE(v, 0.0);
  EXPECT_LE(u + v, 1.0);

  // Without barycentrics: the same triangles and depths, no bary buffer.
  RasterOutput ids;
  r.rasterize(clip_positions(sphere.V, cam), sphere.F, 64, 64, &ids, /*barycentrics=*/false);
  EXPECT_EQ(ids.tri, out.tri);
  EXPECT_EQ(ids.depth, out.depth);
  EXPECT_TRUE(ids.bary.empty());
}

TEST(Interpolate, BackwardIsTheAdjoint) {
  const TriMesh sphere = make_icosphere(0.8, 2);
  const Camera cam = make_perspective_camera({0.5, 0.4, 3}, {0, 0, 0}, {0, 1, 0}, 40.0, 50, 40);
  Rasterizer r;
  RasterOutput out;
  r.rasterize(clip_positions(sphere.V, cam), sphere.F, 50, 40, &out);
  Rng rng(5);
  // Attributes with their own index buffer (a permuted copy), as UVs would have.
  const int na = int(sphere.V.rows());
  std::vector<int> perm(na);
  for (int i = 0; i < na; ++i) perm[i] = (i * 7 + 3) % na;
  MatX3i AF = sphere.F;
  for (int i = 0; i < AF.size(); ++i) AF.data()[i] = perm[AF.data()[i]];
  MatXd A(na, 2);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = rng.normal();
  const auto img = interpolate(A, AF, out);
  std::vector<double> w(img.size());
  for (double& x : w) x = rng.normal();
  double lhs = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) lhs += img[i] * w[i];
  MatXd dA = MatXd::Zero(na, 2);
  interpolate_backward(A, AF, out, w, &dA, nullptr);
  const double rhs = (A.array() * dA.array()).sum();
  EXPECT_NEAR(lhs, rhs, 1e-9 * std::abs(lhs) + 1e-9);
}

// Losses through interpolate (barycentrics) and depth on a sheet that fills the whole image (no
// silhouette): continuous functions of the vertex positions, so rasterize_backward must match
// central differences to near round-off. The two paths are checked separately, so an error in
// one cannot hide behind the other.
struct SheetCase {
  TriMesh g = make_grid(4.0, 4.0, 10, 10);
  Camera cam = make_perspective_camera({0.3, 0.4, 3}, {0, 0, 0}, {0, 1, 0}, 40.0, 64, 64);
  MatXd A;
  std::vector<double> w, wd;
  Rasterizer r;
  RasterOutput out;

  // bary_weight / depth_weight switch the two paths on or off.
  SheetCase(double bary_weight, double depth_weight) {
    Rng rng(9);
    for (int i = 0; i < g.V.rows(); ++i) g.V(i, 2) = 0.3 * std::sin(2.0 * g.V(i, 0)) * std::cos(g.V(i, 1));
    A.resize(g.V.rows(), 2);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = rng.normal();
    const int np = 64 * 64;
    w.resize(2 * np);
    wd.resize(np);
    for (double& x : w) x = bary_weight * rng.uniform(0.5, 1.5);
    for (double& x : wd) x = depth_weight * rng.uniform(0.5, 1.5) * 20.0;
  }
  double loss(const MatX3d& V) {
    r.rasterize(clip_positions(V, cam), g.F, 64, 64, &out);
    const auto img = interpolate(A, g.F, out);
    double L = 0.0;
    for (std::size_t i = 0; i < img.size(); ++i) L += w[i] * img[i];
    for (std::size_t p = 0; p < wd.size(); ++p) L += wd[p] * out.depth[p];
    return L;
  }
  MatX3d gradient() {
    loss(g.V);
    for (int t : out.tri) EXPECT_GE(t, 0);
    std::vector<double> d_bary;
    interpolate_backward(A, g.F, out, w, nullptr, &d_bary);
    const MatX4d clip = clip_positions(g.V, cam);
    MatX4d d_clip = MatX4d::Zero(clip.rows(), 4);
    r.rasterize_backward(clip, g.F, out, d_bary, wd, &d_clip);
    MatX3d grad = MatX3d::Zero(g.V.rows(), 3);
    clip_positions_backward(cam, d_clip, &grad);
    return grad;
  }
  // Worst relative error of the directional derivative over random unit directions; h small
  // enough that no pixel centre crosses an edge (the loss has kinks there).
  double worst_fd_error(double h) {
    const MatX3d grad = gradient();
    Rng rng(21);
    double worst = 0.0;
    for (int k = 0; k < 6; ++k) {
      MatX3d D(g.V.rows(), 3);
      for (int i = 0; i < D.size(); ++i) D.data()[i] = rng.normal();
      D /= D.norm();
      const double fd = (loss(g.V + h * D) - loss(g.V - h * D)) / (2 * h);
      const double an = (grad.array() * D.array()).sum();
      worst = std::max(worst, std::abs(fd - an) / std::max(std::abs(an), 1e-3 * grad.norm()));
    }
    return worst;
  }
};

TEST(Rasterize, BarycentricGradientMatchesFiniteDifferences) {
  SheetCase c(1.0, 0.0);
  EXPECT_LT(c.worst_fd_error(1e-6), 1e-6);
}

TEST(Rasterize, DepthGradientMatchesFiniteDifferences) {
  // The depth sum is large (about 1e5) next to its derivatives, so the central difference needs
  // a larger step to rise above round-off; depth is smooth between edge crossings.
  SheetCase c(0.0, 1.0);
  EXPECT_LT(c.worst_fd_error(1e-4), 1e-5);
}

}  // namespace
}  // namespace gg
