#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"
#include "gg/core/rng.h"
#include "gg/mesh/primitives.h"
#include "gg/render/mesh_renderer.h"
#include "gg/render/render_loss_2d.h"
#include "gg/render/shading.h"
#include "test_meshes.h"

namespace gg {
namespace {

MatX3d random_direction(Rng& rng, Eigen::Index rows) {
  MatX3d D(rows, 3);
  for (Eigen::Index i = 0; i < D.size(); ++i) D.data()[i] = rng.normal();
  return D / D.norm() * std::sqrt(double(rows));  // about unit length per vertex
}

// A bumpy open sheet, tilted toward the camera.
TriMesh bumpy_sheet() {
  TriMesh g = make_grid(1.6, 1.2, 14, 10);
  for (int i = 0; i < g.V.rows(); ++i)
    g.V(i, 2) = 0.15 * std::sin(3.0 * g.V(i, 0)) * std::cos(2.0 * g.V(i, 1));
  Eigen::Matrix3d R = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()))
                          .toRotationMatrix();
  g.V = g.V * R.transpose();
  return g;
}

using test::blob;
using test::smooth_direction;

TEST(Shading, GradientMatchesFiniteDifferences) {
  const TriMesh m = blob();
  for (int ortho = 0; ortho < 2; ++ortho) {
    const Camera cam = ortho ? make_orthographic_camera({1, 1, 3}, {0, 0, 0}, {0, 1, 0}, 1.2, 64, 64)
                             : make_perspective_camera({1, 1, 3}, {0, 0, 0}, {0, 1, 0}, 40, 64, 64);
    Rng rng(2);
    Eigen::VectorXd w(m.F.rows());
    for (int i = 0; i < w.size(); ++i) w[i] = rng.normal();
    MatX3d g = MatX3d::Zero(m.V.rows(), 3);
    shade_faces_backward(m.V, m.F, cam, {}, w, &g);
    for (int k = 0; k < 4; ++k) {
      const MatX3d D = random_direction(rng, m.V.rows());
      const double h = 1e-6;
      const double fd = (shade_faces(m.V + h * D, m.F, cam).dot(w) -
                         shade_faces(m.V - h * D, m.F, cam).dot(w)) / (2 * h);
      EXPECT_NEAR(fd, (g.array() * D.array()).sum(), 1e-5 * (1 + std::abs(fd)));
    }
  }
}

// Directional finite differences of L = sum(weights * image) with antialiasing on. FD of a
// rasterizer is noisy (interior edges crossing pixel centres switch the flat shade), so the step
// moves vertices by ~1e-3 of the mesh size and the comparison is over several directions at once.
void check_render_gradient(const TriMesh& m, const Camera& cam, const ShadingOptions& shading,
                           double tol) {
  RenderOptions ro;
  ro.shading = shading;
  MeshRenderer r(m.F);
  const std::size_t np = std::size_t(cam.width) * cam.height;
  std::vector<double> w(2 * np);
  for (std::size_t p = 0; p < np; ++p) {
    const double x = double(p % cam.width) / cam.width, y = double(p / cam.width) / cam.height;
    w[2 * p] = 1.0 + 0.5 * std::sin(6 * x + 1) * std::cos(5 * y);
    w[2 * p + 1] = 0.7 + 0.4 * std::cos(4 * x - 3 * y);
  }
  auto loss = [&](const MatX3d& V) {
    const auto& img = r.forward(V, cam, ro);
    double L = 0;
    for (std::size_t i = 0; i < img.size(); ++i) L += w[i] * img[i];
    return L;
  };
  loss(m.V);
  MatX3d g = MatX3d::Zero(m.V.rows(), 3);
  r.backward(m.V, w, &g);
  Rng rng(17);
  std::vector<double> fd, an;
  for (int k = 0; k < 8; ++k) {
    const MatX3d D = smooth_direction(rng, m.V);
    const double h = 2e-3;
    fd.push_back((loss(m.V + h * D) - loss(m.V - h * D)) / (2 * h));
    an.push_back((g.array() * D.array()).sum());
  }
  double err = 0, ref = 0;
  for (std::size_t k = 0; k < fd.size(); ++k) {
    err += (fd[k] - an[k]) * (fd[k] - an[k]);
    ref += an[k] * an[k];
  }
  EXPECT_LT(std::sqrt(err / ref), tol);
  // Directions with a sizeable derivative must agree in sign.
  const double rms = std::sqrt(ref / fd.size());
  for (std::size_t k = 0; k < fd.size(); ++k)
    if (std::abs(an[k]) > 0.3 * rms) {
      EXPECT_GT(fd[k] * an[k], 0.0) << "direction " << k;
    }
}

TEST(MeshRenderer, SilhouetteGradientOnOpenSheet) {
  ShadingOptions flat{1.0, 0.0};  // constant shade: only the silhouette moves the image
  check_render_gradient(bumpy_sheet(), make_perspective_camera({0.2, 0.3, 4}, {0, 0, 0}, {0, 1, 0}, 40, 128, 128), flat, 0.05);
}

// Closed meshes are harder: along the contour front- and back-facing triangles overlap in slivers
// and the crossing edge is found less reliably, so the tolerance is looser.
TEST(MeshRenderer, SilhouetteGradientOnClosedMesh) {
  ShadingOptions flat{1.0, 0.0};
  check_render_gradient(blob(), make_perspective_camera({0.5, 0.8, 4}, {0, 0, 0}, {0, 1, 0}, 40, 128, 128), flat, 0.1);
  check_render_gradient(blob(), make_orthographic_camera({3, 0.8, 1}, {0, 0, 0}, {0, 1, 0}, 1.3, 128, 128), flat, 0.1);
}

TEST(MeshRenderer, ShadedGradientOnOpenSheetAndClosedMesh) {
  check_render_gradient(bumpy_sheet(), make_perspective_camera({0.2, 0.3, 4}, {0, 0, 0}, {0, 1, 0}, 40, 128, 128), {}, 0.05);
  check_render_gradient(blob(), make_perspective_camera({0.5, 0.8, 4}, {0, 0, 0}, {0, 1, 0}, 40, 128, 128), {}, 0.1);
}

TEST(MeshRenderer, AlphaIsCoverage) {
  // A square seen head-on with orthographic projection: the antialiased alpha sums to its area in
  // pixels, whatever the sub-pixel offset.
  const TriMesh g = make_grid(1.0, 1.0, 3, 3);
  MeshRenderer r(g.F);
  Rng rng(4);
  for (int t = 0; t < 5; ++t) {
    const double jx = rng.uniform(-0.05, 0.05), jy = rng.uniform(-0.05, 0.05);
    const Camera cam = make_orthographic_camera({jx, jy, 3}, {jx, jy, 0}, {0, 1, 0}, 1.0, 64, 64);
    const auto& img = r.forward(g.V, cam);
    double area = 0.0;
    for (std::size_t p = 0; p < img.size() / 2; ++p) area += img[2 * p + 1];
    EXPECT_NEAR(area, 32.0 * 32.0, 0.5) << "trial " << t;  // side 1 of 2 visible: 32 px
  }
}

// alpha_only renders the same alpha and gives the same alpha gradient as a full render, bit for
// bit, on meshes whose silhouettes overlap other parts of the surface (a closed blob and two
// crossing bumpy sheets).
TEST(MeshRenderer, AlphaOnlyMatchesTheFullRenderExactly) {
  TriMesh sheets = bumpy_sheet();
  {
    const TriMesh b = bumpy_sheet();
    const Eigen::Index nv = sheets.V.rows(), nf = sheets.F.rows();
    sheets.V.conservativeResize(2 * nv, 3);
    sheets.F.conservativeResize(2 * nf, 3);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    sheets.V.bottomRows(nv) = (b.V * R.transpose()).rowwise() + Eigen::RowVector3d(0.2, 0.1, 0.3);
    sheets.F.bottomRows(nf) = b.F.array() + int(nv);
  }
  const Camera cam = make_perspective_camera({0.5, 0.8, 4}, {0, 0, 0}, {0, 1, 0}, 40, 96, 80);
  for (const TriMesh& m : {blob(), sheets}) {
    MeshRenderer full(m.F), alpha(m.F);
    RenderOptions ao;
    ao.alpha_only = true;
    const std::vector<double> img_full = full.forward(m.V, cam);
    const std::vector<double>& img_alpha = alpha.forward(m.V, cam, ao);
    ASSERT_EQ(img_full.size(), img_alpha.size());
    int partial = 0;
    for (std::size_t p = 0; p < img_full.size() / 2; ++p) {
      EXPECT_EQ(img_full[2 * p + 1], img_alpha[2 * p + 1]) << "pixel " << p;
      partial += img_full[2 * p + 1] > 0.0 && img_full[2 * p + 1] < 1.0;
    }
    EXPECT_GT(partial, 50);  // antialiased edges were there to compare
    std::vector<double> w(img_full.size(), 0.0);
    for (std::size_t p = 0; p < w.size() / 2; ++p) w[2 * p + 1] = std::sin(0.37 * double(p));
    MatX3d g_full = MatX3d::Zero(m.V.rows(), 3), g_alpha = MatX3d::Zero(m.V.rows(), 3);
    full.backward(m.V, w, &g_full);
    alpha.backward(m.V, w, &g_alpha);
    EXPECT_GT(g_full.norm(), 0.0);
    EXPECT_TRUE((g_full.array() == g_alpha.array()).all());
  }
}

TEST(RenderLoss2D, ZeroOnItsOwnTargetsAndPositiveElsewhere) {
  const TriMesh m = blob();
  RenderLossOptions o;
  o.size = 64;
  RenderLoss2D loss(m.F, o);
  Rng rng(1);
  std::vector<TargetView> targets;
  for (const Camera& c : loss.sample_views(rng)) targets.push_back(render_target_view(m.V, m.F, c));
  ASSERT_EQ(targets.size(), 4u);
  MatX3d g;
  EXPECT_EQ(loss.value_and_grad(m.V, targets, &g), 0.0);
  EXPECT_EQ(g.norm(), 0.0);
  EXPECT_GT(loss.value_and_grad(m.V * 0.9, targets, &g), 0.01);
  EXPECT_GT(g.norm(), 0.0);
}

TEST(RenderLoss2D, GradientMatchesFiniteDifferences) {
  const TriMesh m = blob();
  const TriMesh guide = make_icosphere(0.75, 3);  // its own F
  RenderLossOptions o;
  o.size = 128;
  RenderLoss2D loss(m.F, o);
  Rng rng(3);
  std::vector<TargetView> targets;
  for (const Camera& c : loss.sample_views(rng))
    targets.push_back(render_target_view(guide.V, guide.F, c));
  MatX3d g;
  loss.value_and_grad(m.V, targets, &g);
  std::vector<double> fd, an;
  for (int k = 0; k < 6; ++k) {
    const MatX3d D = smooth_direction(rng, m.V);
    const double h = 2e-3;
    fd.push_back((loss.value_and_grad(m.V + h * D, targets, nullptr) -
                  loss.value_and_grad(m.V - h * D, targets, nullptr)) / (2 * h));
    an.push_back((g.array() * D.array()).sum());
  }
  double err = 0, ref = 0;
  for (std::size_t k = 0; k < fd.size(); ++k) {
    err += (fd[k] - an[k]) * (fd[k] - an[k]);
    ref += an[k] * an[k];
  }
  EXPECT_LT(std::sqrt(err / ref), 0.1);
}

// The two components of L_2D separately: the shade (RGB) term alone (alpha_weight 0), the alpha
// term as the difference between alpha_weight 1 and 0, and linearity in alpha_weight for both
// the value and the gradient (an alpha gradient that ignores alpha_weight fails here).
TEST(RenderLoss2D, ShadeAndAlphaComponentsAndAlphaWeight) {
  const TriMesh m = blob();
  const TriMesh guide = make_icosphere(0.75, 3);
  Rng rng(13);
  auto make = [&](double aw) {
    RenderLossOptions o;
    o.size = 128;
    o.alpha_weight = aw;
    return RenderLoss2D(m.F, o);
  };
  RenderLoss2D l0 = make(0.0), l1 = make(1.0), l3 = make(3.0);
  std::vector<TargetView> targets;
  for (const Camera& c : l0.sample_views(rng)) targets.push_back(render_target_view(guide.V, guide.F, c));
  MatX3d g0, g1, g3;
  const double e0 = l0.value_and_grad(m.V, targets, &g0);
  const double e1 = l1.value_and_grad(m.V, targets, &g1);
  const double e3 = l3.value_and_grad(m.V, targets, &g3);
  ASSERT_GT(e0, 0.0);
  ASSERT_GT(e1 - e0, 0.0);
  EXPECT_NEAR(e3 - e0, 3.0 * (e1 - e0), 1e-12 * e3);
  EXPECT_LT((g3 - g0 - 3.0 * (g1 - g0)).norm(), 1e-10 * g3.norm());
  EXPECT_GT((g1 - g0).norm(), 0.1 * g0.norm());  // both components move the vertices

  // Central differences of each component along smooth directions.
  auto rms_error = [&](const std::function<double(const MatX3d&)>& E, const MatX3d& g) {
    double err = 0, ref = 0;
    Rng r2(17);
    for (int k = 0; k < 6; ++k) {
      const MatX3d D = smooth_direction(r2, m.V);
      const double h = 2e-3;
      const double fd = (E(m.V + h * D) - E(m.V - h * D)) / (2 * h);
      const double an = (g.array() * D.array()).sum();
      err += (fd - an) * (fd - an);
      ref += an * an;
    }
    return std::sqrt(err / ref);
  };
  // The shade alone is the noisier part: interior triangle-id changes move it in steps.
  EXPECT_LT(rms_error([&](const MatX3d& X) { return l0.value_and_grad(X, targets, nullptr); }, g0), 0.25);
  EXPECT_LT(rms_error([&](const MatX3d& X) {
              return l1.value_and_grad(X, targets, nullptr) - l0.value_and_grad(X, targets, nullptr);
            }, g1 - g0), 0.1);
}

TEST(RenderLoss2D, SilhouetteLossGradientMatchesFiniteDifferences) {
  const TriMesh m = blob();
  RenderLoss2D loss(m.F);
  const Camera cam = make_perspective_camera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 40, 128, 128);
  RenderImage mask{128, 128, 1, std::vector<double>(128 * 128, 0.0)};
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x)
      mask.data[y * 128 + x] = (std::pow((x - 60) / 40.0, 2) + std::pow((y - 66) / 30.0, 2)) < 1.0;
  MatX3d g;
  const double e = loss.silhouette_loss(m.V, cam, mask, &g);
  EXPECT_GT(e, 0.0);
  Rng rng(8);
  std::vector<double> fd, an;
  for (int k = 0; k < 6; ++k) {
    const MatX3d D = smooth_direction(rng, m.V);
    const double h = 2e-3;
    fd.push_back((loss.silhouette_loss(m.V + h * D, cam, mask, nullptr) -
                  loss.silhouette_loss(m.V - h * D, cam, mask, nullptr)) / (2 * h));
    an.push_back((g.array() * D.array()).sum());
  }
  double err = 0, ref = 0;
  for (std::size_t k = 0; k < fd.size(); ++k) {
    err += (fd[k] - an[k]) * (fd[k] - an[k]);
    ref += an[k] * an[k];
  }
  EXPECT_LT(std::sqrt(err / ref), 0.1);
  RenderImage bad = mask;
  bad.width = 64;
  EXPECT_THROW(loss.silhouette_loss(m.V, cam, bad, nullptr), InvalidInputError);

  // IoU: against its own hard silhouette 1, against an empty mask 0, in between for the ellipse.
  double iou = -1.0;
  loss.silhouette_loss(m.V, cam, mask, nullptr, &iou);
  EXPECT_GT(iou, 0.0);
  EXPECT_LT(iou, 1.0);
  MeshRenderer r(m.F);
  const TargetView own = r.render(m.V, cam);
  RenderImage hard = own.alpha;
  for (double& a : hard.data) a = a > 0.5 ? 1.0 : 0.0;
  loss.silhouette_loss(m.V, cam, hard, nullptr, &iou);
  EXPECT_DOUBLE_EQ(iou, 1.0);
  RenderImage empty{128, 128, 1, std::vector<double>(128 * 128, 0.0)};
  loss.silhouette_loss(m.V, cam, empty, nullptr, &iou);
  EXPECT_DOUBLE_EQ(iou, 0.0);
}

TEST(RenderLoss2D, BitwiseIdenticalWithOneAndTwoThreads) {
  const TriMesh m = make_icosphere(0.8, 4);
  const TriMesh guide = blob();
  RenderLossOptions o;
  o.size = 96;
  Rng rng(5);
  RenderLoss2D loss(m.F, o);
  std::vector<TargetView> targets;
  for (const Camera& c : loss.sample_views(rng))
    targets.push_back(render_target_view(guide.V, guide.F, c));
  MatX3d g1, g2;
  set_num_threads(1);
  const double e1 = loss.value_and_grad(m.V, targets, &g1);
  set_num_threads(2);
  const double e2 = loss.value_and_grad(m.V, targets, &g2);
  RenderLoss2D fresh(m.F, o);
  MatX3d g3;
  const double e3 = fresh.value_and_grad(m.V, targets, &g3);
  set_num_threads(0);
  EXPECT_EQ(e1, e2);
  EXPECT_EQ(e1, e3);
  ASSERT_EQ(g1.rows(), g2.rows());
  EXPECT_TRUE((g1.array() == g2.array()).all());
  EXPECT_TRUE((g1.array() == g3.array()).all());
  EXPECT_GT(g1.norm(), 0.0);
}

TEST(RenderLoss2D, RejectsTargetsOfTheWrongSize) {
  const TriMesh m = blob();
  RenderLoss2D loss(m.F);
  const Camera cam = make_perspective_camera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 40, 32, 32);
  TargetView t = render_target_view(m.V, m.F, cam);
  t.camera.width = 33;
  EXPECT_THROW(loss.value_and_grad(m.V, {t}, nullptr), InvalidInputError);
  EXPECT_THROW(loss.value_and_grad(m.V, {}, nullptr), InvalidInputError);
}

}  // namespace
}  // namespace gg
