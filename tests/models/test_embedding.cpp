// The image-embedding loss: the encoder contract (loading, checks, preprocessing), the cosine
// distance, and the whole term's value and gradient through the encoder and the rasterizer.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>

#include <Eigen/Geometry>

#include "gg/core/errors.h"
#include "gg/core/rng.h"
#include "gg/mesh/primitives.h"
#include "gg/models/cosine_distance.h"
#include "gg/models/embedding_term.h"
#include "gg/models/image_encoder.h"
#include "gg/models/image_pair_metric.h"
#include "test_meshes.h"
#include "test_temp_dir.h"
#include "tiny_models.h"

namespace gg {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "";
}

RenderImage uniform_image(int size, double r, double g, double b) {
  RenderImage im{size, size, 3, std::vector<double>(std::size_t(size) * size * 3)};
  for (std::size_t p = 0; p < std::size_t(size) * size; ++p) {
    im.data[3 * p] = r;
    im.data[3 * p + 1] = g;
    im.data[3 * p + 2] = b;
  }
  return im;
}

RenderImage smooth_image(int size, int seed) {
  Rng rng{std::uint64_t(seed)};
  double a[6];
  for (double& x : a) x = rng.uniform(0.5, 4.0);
  RenderImage im{size, size, 3, std::vector<double>(std::size_t(size) * size * 3)};
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      for (int c = 0; c < 3; ++c)
        im.data[(std::size_t(y) * size + x) * 3 + c] =
            0.5 + 0.4 * std::sin(a[c] * x / size + a[c + 3] * y / size + c);
  return im;
}

using test::blob;
using test::smooth_direction;

TEST(CosineDistance, KnownValues) {
  Eigen::MatrixXd T(3, 2);
  T << 1, 0, 0, 2, 3, 4;
  Eigen::MatrixXd same = 2.5 * T, opposite = -T, orthogonal(3, 2);
  orthogonal << 0, 1, 5, 0, -4, 3;
  EXPECT_NEAR(cosine_distance_loss(same, T, nullptr), 0.0, 1e-15);
  EXPECT_NEAR(cosine_distance_loss(opposite, T, nullptr), 2.0, 1e-15);
  EXPECT_NEAR(cosine_distance_loss(orthogonal, T, nullptr), 1.0, 1e-15);
  Eigen::MatrixXd mixed = same;
  mixed.row(1) = opposite.row(1);  // one of three rows opposite: mean (0 + 2 + 0) / 3
  EXPECT_NEAR(cosine_distance_loss(mixed, T, nullptr), 2.0 / 3.0, 1e-15);
}

TEST(CosineDistance, GradientMatchesFiniteDifferences) {
  Rng rng(5);
  Eigen::MatrixXd E(4, 6), T(4, 6);
  for (Eigen::Index i = 0; i < E.size(); ++i) E.data()[i] = rng.normal(), T.data()[i] = rng.normal();
  Eigen::MatrixXd g;
  cosine_distance_loss(E, T, &g);
  const double h = 1e-6;
  for (Eigen::Index i = 0; i < E.size(); ++i) {
    Eigen::MatrixXd a = E, b = E;
    a.data()[i] += h;
    b.data()[i] -= h;
    const double fd = (cosine_distance_loss(a, T, nullptr) - cosine_distance_loss(b, T, nullptr)) / (2 * h);
    EXPECT_NEAR(fd, g.data()[i], 1e-8) << i;
  }
}

TEST(ImageEncoder, LoadsASavedModelAndReportsItsDimension) {
  test::TempDir d;
  test::write_tiny_encoder(d / "enc.pt", 10);
  ImageEncoder enc(d / "enc.pt");
  EXPECT_EQ(enc.dimension(), 10);
  const Eigen::MatrixXd E = enc.forward({smooth_image(64, 1), smooth_image(64, 2), smooth_image(64, 1)});
  ASSERT_EQ(E.rows(), 3);
  ASSERT_EQ(E.cols(), 10);
  EXPECT_LT((E.row(0) - E.row(2)).norm(), 1e-6);   // the same image, the same embedding
  EXPECT_GT((E.row(0) - E.row(1)).norm(), 1e-3);   // another image, another embedding
}

// What the model sees: bilinear resize to 224^2 then (x - mean) / std per channel; the mean
// encoder returns exactly that per channel for a uniform image.
TEST(ImageEncoder, AppliesClipNormalisation) {
  test::TempDir d;
  test::write_mean_encoder(d / "mean.pt");
  ImageEncoder enc(d / "mean.pt");
  const Eigen::MatrixXd E = enc.forward({uniform_image(100, 0.2, 0.5, 0.9)});
  const double v[3] = {0.2, 0.5, 0.9};
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(E(0, c), (v[c] - kClipMean[c]) / kClipStd[c], 1e-5) << c;
}

TEST(ImageEncoder, RefusesFilesThatBreakTheContract) {
  test::TempDir d;
  std::ofstream(d / "text.pt") << "this is not a TorchScript archive\n";
  EXPECT_NE(error_of([&] { ImageEncoder e(d / "text.pt"); }).find("not a TorchScript model"), std::string::npos);
  test::write_wrong_shape_encoder(d / "shape.pt");
  const std::string shape = error_of([&] { ImageEncoder e(d / "shape.pt"); });
  EXPECT_NE(shape.find("has shape [2, 3, 1]"), std::string::npos) << shape;
  EXPECT_EQ(shape.rfind((d / "shape.pt").string(), 0), 0u) << shape;  // names the file first
  test::write_tuple_encoder(d / "tuple.pt");
  EXPECT_NE(error_of([&] { ImageEncoder e(d / "tuple.pt"); }).find("not a tensor"), std::string::npos);
  EXPECT_THROW(ImageEncoder(d / "missing.pt"), IoError);
  // An LPIPS model (two inputs) is not an image encoder.
  test::write_tiny_lpips(d / "lpips.pt");
  EXPECT_NE(error_of([&] { ImageEncoder e(d / "lpips.pt"); }).find("the model failed"), std::string::npos);
}

// dL/dpixels of L = cosine distance(enc(images), T), in double precision, against central
// differences in random pixel directions: this is the encoder half of the term's chain rule.
TEST(ImageEncoder, PixelGradientMatchesFiniteDifferences) {
  test::TempDir d;
  test::write_tiny_encoder(d / "enc.pt", 8);
  ImageEncoder enc(d / "enc.pt", {.input_size = 224, .double_precision = true});
  std::vector<RenderImage> images = {smooth_image(96, 3), smooth_image(96, 4)};
  const Eigen::MatrixXd T = enc.forward({smooth_image(96, 7), smooth_image(96, 8)});
  const Eigen::MatrixXd E = enc.forward(images, true);
  Eigen::MatrixXd dE;
  cosine_distance_loss(E, T, &dE);
  const std::vector<std::vector<double>> g = enc.backward(dE);
  ASSERT_EQ(g.size(), 2u);
  ASSERT_EQ(g[0].size(), images[0].data.size());
  auto L = [&](const std::vector<RenderImage>& im) { return cosine_distance_loss(enc.forward(im), T, nullptr); };
  Rng rng(9);
  for (int k = 0; k < 4; ++k) {
    std::vector<RenderImage> plus = images, minus = images;
    double an = 0.0;
    const double h = 1e-5;
    for (std::size_t i = 0; i < images.size(); ++i)
      for (std::size_t p = 0; p < images[i].data.size(); ++p) {
        const double dir = rng.normal();
        plus[i].data[p] += h * dir;
        minus[i].data[p] -= h * dir;
        an += g[i][p] * dir;
      }
    const double fd = (L(plus) - L(minus)) / (2 * h);
    EXPECT_NEAR(fd, an, 1e-7 + 1e-6 * std::abs(an)) << "direction " << k;
  }
}

TEST(EmbeddingTerm, ZeroOnTheGuideItselfAndPositiveElsewhere) {
  test::TempDir d;
  test::write_tiny_encoder(d / "enc.pt", 8);
  auto enc = std::make_shared<ImageEncoder>(d / "enc.pt");
  const TriMesh guide = blob();
  EmbeddingTermOptions o;
  o.size = 96;
  o.bank = 6;
  EmbeddingTerm term(enc, guide.F, guide.V, guide.F, o);
  ASSERT_EQ(term.guide_embeddings().rows(), 6);
  EXPECT_NEAR(term.loss(guide.V, {0, 1, 2, 3, 4, 5}, nullptr), 0.0, 1e-6);
  const TriMesh other = make_icosphere(0.6, 2);
  EmbeddingTerm other_term(enc, other.F, guide.V, guide.F, o);
  const double L = other_term.loss(other.V, {0, 1, 2, 3, 4, 5}, nullptr);
  EXPECT_GT(L, 1e-4);
  EXPECT_LE(L, 2.0);

  // Through the LossTerm interface: the weight multiplies, the unweighted value is logged.
  Rng rng(1);
  LossWeights w({{"embed", 4.0}});
  const LossState state{other.V, Eigen::MatrixXd(), 0, &rng, &w};
  LossLog log;
  MatX3d g;
  const double E = other_term.value_and_gradient(state, &g, log);
  ASSERT_TRUE(log.count("embed"));
  EXPECT_NEAR(E, 4.0 * log["embed"], 1e-12);
  EXPECT_TRUE(g.allFinite());
  EXPECT_GT(g.norm(), 0.0);
  const LossState no_rng{other.V, Eigen::MatrixXd(), 0, nullptr, &w};
  EXPECT_THROW(other_term.value_and_gradient(no_rng, &g, log), InvalidInputError);
}

// A bumpy open sheet, tilted toward the cameras.
TriMesh bumpy_sheet() {
  TriMesh g = make_grid(1.6, 1.2, 14, 10);
  for (int i = 0; i < g.V.rows(); ++i)
    g.V(i, 2) = 0.15 * std::sin(3.0 * g.V(i, 0)) * std::cos(2.0 * g.V(i, 1));
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
  g.V = g.V * R.transpose();
  return g;
}

// Relative error of the analytic directional derivatives against central differences along
// smooth displacement fields, over several directions together; directions with a sizeable
// derivative must also agree in sign.
double chain_error(EmbeddingTerm& term, const MatX3d& V, const std::vector<int>& views, int seed) {
  MatX3d g;
  term.loss(V, views, &g);
  Rng rng{std::uint64_t(seed)};
  std::vector<double> fd, an;
  for (int k = 0; k < 6; ++k) {
    const MatX3d D = smooth_direction(rng, V);
    const double h = 2e-3;
    fd.push_back((term.loss(V + h * D, views, nullptr) - term.loss(V - h * D, views, nullptr)) / (2 * h));
    an.push_back((g.array() * D.array()).sum());
  }
  double err = 0, ref = 0;
  for (std::size_t k = 0; k < fd.size(); ++k) {
    err += (fd[k] - an[k]) * (fd[k] - an[k]);
    ref += an[k] * an[k];
  }
  EXPECT_GT(ref, 0.0);
  const double rms = std::sqrt(ref / fd.size());
  for (std::size_t k = 0; k < fd.size(); ++k)
    if (std::abs(an[k]) > 0.3 * rms) {
      EXPECT_GT(fd[k] * an[k], 0.0) << "direction " << k;
    }
  return std::sqrt(err / ref);
}

// The whole chain: dL/dV through the encoder (autograd), the resize and normalisation, and the
// rasterizer's backward (shading and antialiased silhouettes). The rasterizer differentiates
// silhouettes and face normals but not the shade steps at interior edges (flat shading), so:
// with a constant shade only silhouettes move the image and the check is tight; with the default
// shading the normals' gradient is exact and the sheet stays as tight.
TEST(EmbeddingTerm, GradientMatchesFiniteDifferencesThroughTheRenderer) {
  test::TempDir d;
  test::write_smooth_encoder(d / "enc.pt", 6);
  auto enc = std::make_shared<ImageEncoder>(d / "enc.pt", ImageEncoderOptions{.input_size = 224, .double_precision = true});
  const TriMesh guide = make_icosphere(0.75, 3);
  EmbeddingTermOptions o;
  o.size = 128;
  o.bank = 3;
  o.render.shading = ShadingOptions{1.0, 0.0};
  const TriMesh sheet = bumpy_sheet();
  EmbeddingTerm flat(enc, sheet.F, guide.V, guide.F, o);
  EXPECT_LT(chain_error(flat, sheet.V, {0, 1, 2}, 21), 0.03);  // measured 0.011
  o.render.shading = ShadingOptions{};
  EmbeddingTerm shaded(enc, sheet.F, guide.V, guide.F, o);
  EXPECT_LT(chain_error(shaded, sheet.V, {0, 1, 2}, 22), 0.03);  // measured 0.012
  const TriMesh m = blob();
  EmbeddingTerm closed(enc, m.F, guide.V, guide.F, o);
  // Closed meshes: front- and back-facing slivers along the contour make the rasterizer's own
  // silhouette gradient looser (tests/render, SilhouetteGradientOnClosedMesh); measured 0.16.
  EXPECT_LT(chain_error(closed, m.V, {0, 1, 2}, 23), 0.25);
}

TEST(ImagePairMetric, DistancesOfPairs) {
  test::TempDir d;
  test::write_tiny_lpips(d / "lpips.pt");
  ImagePairMetric metric(d / "lpips.pt");
  const Eigen::VectorXd dist = metric.distances({smooth_image(64, 1), smooth_image(64, 1)},
                                                {smooth_image(64, 1), smooth_image(64, 2)});
  ASSERT_EQ(dist.size(), 2);
  EXPECT_NEAR(dist[0], 0.0, 1e-12);
  EXPECT_GT(dist[1], 1e-4);
  test::write_tiny_encoder(d / "enc.pt");
  EXPECT_NE(error_of([&] { ImagePairMetric e(d / "enc.pt"); }).find("the model failed"), std::string::npos);
}

}  // namespace
}  // namespace gg
