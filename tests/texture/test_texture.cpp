#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "texture/two_sheets.h"
#include "gg/core/errors.h"
#include "gg/io/image_io.h"
#include "gg/mesh/primitives.h"
#include "gg/texture/back_project.h"
#include "gg/texture/estimate_texture.h"
#include "gg/texture/fill_atlas.h"
#include "gg/texture/painter.h"
#include "gg/texture/texel_geometry.h"
#include "gg/texture/textured_render.h"
#include "test_temp_dir.h"

namespace gg {
namespace {

const cv::Vec3b kSentinel(255, 0, 255);

cv::Mat checkerboard(int w, int h, int cell) {
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.at<cv::Vec3b>(y, x) = ((x / cell + y / cell) % 2) ? cv::Vec3b(230, 200, 30) : cv::Vec3b(20, 40, 210);
  return img;
}

int max_diff(const cv::Vec3b& a, const cv::Vec3b& b) {
  int d = 0;
  for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a[k]) - int(b[k])));
  return d;
}

TEST(TexelGeometry, GridCoversEveryTexelWithPointsOnTheGrid) {
  const TriMesh grid = make_grid(2.0, 2.0, 8, 8);
  const TexelGeometry g = compute_texel_geometry(grid, 64);
  EXPECT_EQ(g.texels.size(), 64u * 64u);
  // Texel (x, y) centre: u = (x + .5)/64, v = 1 - (y + .5)/64 -> point ((u - .5) 2, (v - .5) 2, 0).
  for (std::size_t k = 0; k < g.texels.size(); k += 97) {
    const int t = g.texels[k], x = t % 64, y = t / 64;
    EXPECT_NEAR(g.point(k, 0), ((x + 0.5) / 64 - 0.5) * 2, 1e-9);
    EXPECT_NEAR(g.point(k, 1), (1 - (y + 0.5) / 64 - 0.5) * 2, 1e-9);
    EXPECT_NEAR(std::abs(g.normal(k, 2)), 1.0, 1e-9);
  }
  TriMesh no_uv = grid;
  no_uv.UV.resize(0, 2);
  no_uv.FUV.resize(0, 3);
  EXPECT_THROW(compute_texel_geometry(no_uv, 64), InvalidInputError);
}

// A checkerboard photographed head-on lands on the texels whose points project onto it.
TEST(EstimateTexture, CheckerboardLandsOnTheRightTexels) {
  const int W = 260, H = 240;
  const cv::Mat image = checkerboard(W, H, 20);
  const TriMesh grid = make_grid(2.0, 2.0, 10, 10);
  // s = 100 maps the 2 x 2 grid onto 200 x 200 pixels centred at (130, 120).
  const PixelFromXy A = make_pixel_from_xy(100.0, 130.0, 120.0);
  TextureOptions o;
  o.size = 128;
  o.padding = 4;
  const TextureResult r = estimate_texture(grid, image, cv::Mat(), A, {}, o);
  ASSERT_EQ(r.texture.rows, 128);
  int checked = 0;
  for (int ty = 0; ty < 128; ++ty) {
    for (int tx = 0; tx < 128; ++tx) {
      const double u = (tx + 0.5) / 128, v = 1 - (ty + 0.5) / 128;
      const double x = (u - 0.5) * 2, y = (v - 0.5) * 2;
      const double px = 100 * x + 130, py = -100 * y + 120;
      // Away from the checker edges (bilinear blur and texel footprint).
      const double fx = std::fmod(px, 20.0), fy = std::fmod(py, 20.0);
      if (fx < 2 || fx > 18 || fy < 2 || fy > 18) continue;
      const cv::Vec3b want = image.at<cv::Vec3b>(int(py), int(px));
      ASSERT_LE(max_diff(r.texture.at<cv::Vec3b>(ty, tx), want), 3) << tx << "," << ty;
      ++checked;
    }
  }
  EXPECT_GT(checked, 128 * 128 / 2);
  EXPECT_DOUBLE_EQ(r.report["painted_fraction"].get<double>(), 1.0);
}

// A sphere seen from the front only: the back is filled harmonically, every covered texel and
// every gutter texel within the padding gets a colour, the gutter beyond keeps the sentinel.
TEST(EstimateTexture, UnseenTexelsAreFilledAndGutterPadded) {
  const TriMesh sphere = make_sphere(0.8, 24, 12);
  cv::Mat image(200, 200, CV_8UC3, cv::Scalar(40, 90, 200));
  const PixelFromXy A = make_pixel_from_xy(100.0, 100.0, 100.0);
  TextureOptions o;
  o.size = 128;
  o.padding = 3;
  o.view_selection = false;
  o.mirrored_back = false;
  o.gutter_color = kSentinel;
  const TextureResult r = estimate_texture(sphere, image, cv::Mat(), A, {}, o);
  const TexelGeometry g = compute_texel_geometry(sphere, 128);
  EXPECT_GT(r.report["harmonic_fill_fraction"].get<double>(), 0.3);
  int harmonic = 0;
  for (int t : g.texels) {
    const cv::Vec3b c = r.texture.at<cv::Vec3b>(t / 128, t % 128);
    ASSERT_NE(c, kSentinel);
    // A uniform photo: the harmonic fill of a constant is that constant.
    ASSERT_LE(max_diff(c, cv::Vec3b(40, 90, 200)), 2);
    harmonic += r.source.at<uchar>(t / 128, t % 128) == kTexelHarmonic;
  }
  EXPECT_GT(harmonic, 0);
  cv::Mat chart = cv::Mat::zeros(128, 128, CV_8U);
  for (int t : g.texels) chart.at<uchar>(t / 128, t % 128) = 255;
  cv::Mat near_chart, far_chart;
  cv::dilate(chart, near_chart, cv::Mat::ones(2 * o.padding + 1, 2 * o.padding + 1, CV_8U));
  cv::dilate(chart, far_chart, cv::Mat::ones(2 * o.padding + 3, 2 * o.padding + 3, CV_8U));
  int gutter = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      if (near_chart.at<uchar>(y, x)) {
        ASSERT_NE(r.texture.at<cv::Vec3b>(y, x), kSentinel);
      }
      if (!far_chart.at<uchar>(y, x)) {
        ASSERT_EQ(r.texture.at<cv::Vec3b>(y, x), kSentinel);
        ++gutter;
      }
    }
  EXPECT_GT(gutter, 0);
}

// View selection paints the unseen half with the classical painter: less is left to the fill.
TEST(EstimateTexture, ViewSelectionPaintsWhatTheFrontMisses) {
  const TriMesh sphere = make_sphere(0.8, 24, 12);
  const cv::Mat image = checkerboard(200, 200, 25);
  const PixelFromXy A = make_pixel_from_xy(100.0, 100.0, 100.0);
  TextureOptions o;
  o.size = 128;
  o.mirrored_back = false;
  o.view_size = 128;
  o.max_views = 4;
  const TextureResult r = estimate_texture(sphere, image, cv::Mat(), A, {}, o);
  o.view_selection = false;
  const TextureResult r0 = estimate_texture(sphere, image, cv::Mat(), A, {}, o);
  EXPECT_GT(r.report["views"].size(), 1u);
  EXPECT_LT(r.report["harmonic_fill_fraction"].get<double>(),
            r0.report["harmonic_fill_fraction"].get<double>() - 0.2);
  EXPECT_GT(cv::countNonZero(r.source == kTexelPaintedView), 0);
}


TEST(EstimateTexture, MirroredBackAndBackImageWithDepthTest) {
  const TriMesh m = two_sheets(8);
  cv::Mat image(200, 200, CV_8UC3, cv::Scalar(200, 30, 30));
  image(cv::Rect(0, 0, 100, 200)).setTo(cv::Scalar(30, 30, 200));  // left half red (BGR)
  const PixelFromXy A = make_pixel_from_xy(100.0, 100.0, 100.0);
  TextureOptions o;
  o.size = 128;
  o.view_selection = false;
  // Texel of the back sheet at world x: u = 0.51 + 0.49 (x/2 + .5).
  auto back_texel = [&](const cv::Mat& tex, double x) {
    const double u = 0.51 + 0.49 * (x / 2 + 0.5);
    return tex.at<cv::Vec3b>(64, int(u * 128));
  };
  auto front_texel = [&](const cv::Mat& tex, double x) {
    const double u = 0.49 * (x / 2 + 0.5);
    return tex.at<cv::Vec3b>(64, int(u * 128));
  };
  // Mirrored front: the back at world x has the front's colour at x.
  const TextureResult r = estimate_texture(m, image, cv::Mat(), A, {}, o);
  EXPECT_LE(max_diff(back_texel(r.texture, -0.5), cv::Vec3b(30, 30, 200)), 2);
  EXPECT_LE(max_diff(back_texel(r.texture, 0.5), cv::Vec3b(200, 30, 30)), 2);
  EXPECT_LE(max_diff(front_texel(r.texture, -0.5), cv::Vec3b(30, 30, 200)), 2);
  // A back photo: the back sheet takes it alone (the front image must not leak through the depth
  // test), the front sheet keeps the front image.
  TextureInputs in;
  in.back_image = cv::Mat(200, 200, CV_8UC3, cv::Scalar(20, 220, 20));
  const TextureResult rb = estimate_texture(m, image, cv::Mat(), A, in, o);
  EXPECT_LE(max_diff(back_texel(rb.texture, -0.5), cv::Vec3b(20, 220, 20)), 2);
  EXPECT_LE(max_diff(back_texel(rb.texture, 0.5), cv::Vec3b(20, 220, 20)), 2);
  EXPECT_LE(max_diff(front_texel(rb.texture, 0.5), cv::Vec3b(200, 30, 30)), 2);
  EXPECT_EQ(rb.report["views"][1]["source"], "back image");
}

TEST(MirroredBack, ProjectsToTheFlippedPixel) {
  const Camera front = image_camera(make_pixel_from_xy(80.0, 110.0, 90.0), 220, 180, 5.0);
  const Camera back = mirrored_back_camera(front);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.3, -0.2, 0.4), Eigen::Vector3d(-1.0, 0.5, -0.7)}) {
    const Eigen::Vector2d a = front.project_to_pixel(p), b = back.project_to_pixel(p);
    EXPECT_NEAR(b.x(), 220 - a.x(), 1e-9);
    EXPECT_NEAR(b.y(), a.y(), 1e-9);
  }
  EXPECT_GT(back.forward().z(), 0.99);
}

TEST(TexturedRender, ImageCameraReproducesTheTexture) {
  const TriMesh grid = make_grid(2.0, 2.0, 4, 4);
  const cv::Mat tex = checkerboard(128, 128, 16);
  const Camera cam = image_camera(make_pixel_from_xy(64.0, 64.0, 64.0), 128, 128);
  const TexturedRender r = render_textured(grid, tex, cam);
  EXPECT_EQ(cv::countNonZero(r.mask), 128 * 128);
  int bad = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) bad += max_diff(r.color.at<cv::Vec3b>(y, x), tex.at<cv::Vec3b>(y, x)) > 2;
  EXPECT_EQ(bad, 0);
}

TEST(FillAtlas, PadGrowsExactlyTheRequestedTexels) {
  cv::Mat atlas(32, 32, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat filled = cv::Mat::zeros(32, 32, CV_8U);
  atlas.at<cv::Vec3b>(16, 16) = cv::Vec3b(10, 20, 30);
  filled.at<uchar>(16, 16) = 255;
  pad_atlas(&atlas, &filled, 3);
  EXPECT_EQ(cv::countNonZero(filled), 7 * 7);
  EXPECT_EQ(atlas.at<cv::Vec3b>(19, 13), cv::Vec3b(10, 20, 30));
}

// The definition of pad_atlas, one full scan per pass: the frontier sweep must match it exactly.
static void pad_atlas_full_scan(cv::Mat* atlas, cv::Mat* filled, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    std::vector<std::pair<cv::Point, cv::Vec3b>> next;
    for (int y = 0; y < atlas->rows; ++y)
      for (int x = 0; x < atlas->cols; ++x) {
        if (filled->at<uchar>(y, x)) continue;
        int cnt = 0;
        cv::Vec3i s(0, 0, 0);
        for (int yy = std::max(0, y - 1); yy <= std::min(atlas->rows - 1, y + 1); ++yy)
          for (int xx = std::max(0, x - 1); xx <= std::min(atlas->cols - 1, x + 1); ++xx)
            if (filled->at<uchar>(yy, xx)) {
              s += cv::Vec3i(atlas->at<cv::Vec3b>(yy, xx));
              ++cnt;
            }
        if (cnt == 0) continue;
        next.push_back({{x, y}, cv::Vec3b(cv::saturate_cast<uchar>((s[0] + cnt / 2) / cnt),
                                          cv::saturate_cast<uchar>((s[1] + cnt / 2) / cnt),
                                          cv::saturate_cast<uchar>((s[2] + cnt / 2) / cnt))});
      }
    if (next.empty()) break;
    for (const auto& [p, v] : next) {
      atlas->at<cv::Vec3b>(p) = v;
      filled->at<uchar>(p) = 255;
    }
  }
}

TEST(FillAtlas, PadMatchesTheFullScanDefinition) {
  cv::RNG rng(7);
  for (const int iterations : {1, 4, 200}) {
    cv::Mat atlas(61, 83, CV_8UC3), filled = cv::Mat::zeros(61, 83, CV_8U);
    rng.fill(atlas, cv::RNG::UNIFORM, 0, 256);
    for (int i = 0; i < 12; ++i)
      cv::circle(filled, {rng.uniform(0, 83), rng.uniform(0, 61)}, rng.uniform(1, 6), 255, -1);
    filled.at<uchar>(0, 82) = 255;  // a texel on the border
    cv::Mat a1 = atlas.clone(), f1 = filled.clone(), a2 = atlas.clone(), f2 = filled.clone();
    pad_atlas(&a1, &f1, iterations);
    pad_atlas_full_scan(&a2, &f2, iterations);
    EXPECT_EQ(cv::countNonZero(f1 != f2), 0) << iterations;
    cv::Mat diff;
    cv::absdiff(a1, a2, diff);
    EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << iterations;
    if (iterations == 200) {
      EXPECT_EQ(cv::countNonZero(f1), 61 * 83);
    }
  }
}

TEST(FillAtlas, HarmonicColoursInterpolateBetweenPaintedEnds) {
  const TriMesh grid = make_grid(2.0, 2.0, 16, 2);
  const TexelGeometry g = compute_texel_geometry(grid, 64);
  TexelColors colors(g.texels.size());
  for (std::size_t k = 0; k < g.texels.size(); ++k) {
    const double x = g.point(k, 0);
    if (std::abs(x) < 0.8) continue;
    colors.sum[k] = x < 0 ? cv::Vec3d(0, 0, 0) : cv::Vec3d(200, 200, 200);
    colors.weight[k] = 1.0;
  }
  double fixed = 0;
  const std::vector<cv::Vec3d> c = harmonic_vertex_colors(grid, g, colors, &fixed);
  EXPECT_GT(fixed, 0.1);
  EXPECT_LT(fixed, 0.5);
  // Along a row the colour rises monotonically from the black end to the white end.
  for (int i = 0; i < 16; ++i) EXPECT_LE(c[i][0], c[i + 1][0] + 1e-9);
  EXPECT_NEAR(c[8][0], 100.0, 1.0);  // the middle column, by symmetry
}

TEST(Painter, ClassicalFillsTheHoleFromPaintedPixels) {
  ViewRequest req;
  req.render = cv::Mat(64, 64, CV_8UC3, cv::Scalar(255, 255, 255));  // background white
  req.mask = cv::Mat::zeros(64, 64, CV_8U);
  cv::circle(req.mask, {32, 32}, 24, 255, -1);
  req.render.setTo(cv::Scalar(10, 120, 60), req.mask);
  req.unpainted = cv::Mat::zeros(64, 64, CV_8U);
  cv::circle(req.unpainted, {32, 32}, 8, 255, -1);
  req.render.setTo(cv::Scalar(0, 0, 0), req.unpainted);
  ClassicalPainter p;
  const cv::Mat out = p.paint(req);
  for (int y = 24; y <= 40; ++y)
    for (int x = 24; x <= 40; ++x)
      if (req.unpainted.at<uchar>(y, x)) {
        ASSERT_LE(max_diff(out.at<cv::Vec3b>(y, x), cv::Vec3b(10, 120, 60)), 3);
      }
}

TEST(CommandPainter, RunsARealProgramAndReportsFailures) {
  const gg::test::TempDir tmp;
  const auto dir = tmp / "painter";
  ViewRequest req;
  req.render = checkerboard(48, 40, 8);
  req.mask = cv::Mat(40, 48, CV_8U, cv::Scalar(255));
  req.unpainted = cv::Mat::zeros(40, 48, CV_8U);
  req.depth = cv::Mat(40, 48, CV_32F, cv::Scalar(2.0f));
  CommandPainter cp("/bin/cp {render} {out}", dir, 10);
  const cv::Mat out = cp.paint(req);
  ASSERT_EQ(out.size(), req.render.size());
  EXPECT_EQ(cv::norm(out, req.render, cv::NORM_INF), 0.0);
  CommandPainter bad("/bin/sh -c 'echo no model >&2; exit 2'", dir, 10);
  try {
    bad.paint(req);
    FAIL() << "expected an error";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("failed (exit 2): no model"), std::string::npos) << e.what();
  }
  CommandPainter silent("/bin/true {out}", dir, 10);
  EXPECT_THROW(silent.paint(req), InvalidInputError);
  EXPECT_THROW(CommandPainter("/bin/cp {render} {oops}", dir), InvalidInputError);
  // The whole stage with the external painter in the loop.
  const TriMesh sphere = make_sphere(0.8, 16, 8);
  TextureInputs in;
  in.painter = &cp;
  TextureOptions o;
  o.size = 64;
  o.view_size = 64;
  o.max_views = 2;
  o.mirrored_back = false;
  const TextureResult r = estimate_texture(sphere, checkerboard(200, 200, 25), cv::Mat(),
                                           make_pixel_from_xy(100, 100, 100), in, o);
  EXPECT_EQ(r.report["painter"], "command");
  EXPECT_TRUE(std::filesystem::exists(dir / "view_00_depth.png"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gg
