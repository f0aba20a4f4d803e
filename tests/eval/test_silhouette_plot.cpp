#include <gtest/gtest.h>

#include <numbers>

#include "gg/eval/plot_svg.h"
#include "gg/eval/silhouette.h"
#include "gg/mesh/primitives.h"

TEST(Silhouette, SquareCoversExpectedFraction) {
  // A 1x1 grid in a window of side 2 covers a quarter of the pixels.
  const gg::TriMesh m = gg::make_grid(1.0, 1.0, 4, 4);
  const gg::SilhouetteWindow w{-1, -1, 2, 200};
  const cv::Mat mask = gg::front_silhouette(m.V, m.F, w);
  EXPECT_NEAR(cv::countNonZero(mask) / (200.0 * 200.0), 0.25, 0.01);
}

TEST(Silhouette, IouOfShiftedSquares) {
  gg::TriMesh a = gg::make_grid(1.0, 1.0, 2, 2);
  gg::TriMesh b = a;
  b.V.col(0).array() += 0.5;  // overlap is half of each square: IoU = 0.5 / 1.5
  const gg::SilhouetteWindow w = gg::window_around(a.V, b.V, 400);
  const double iou = gg::mask_iou(gg::front_silhouette(a.V, a.F, w), gg::front_silhouette(b.V, b.F, w));
  EXPECT_NEAR(iou, 1.0 / 3.0, 0.01);
  EXPECT_DOUBLE_EQ(gg::mask_iou(gg::front_silhouette(a.V, a.F, w), gg::front_silhouette(a.V, a.F, w)), 1.0);
}

TEST(Silhouette, SphereIsADisk) {
  const gg::TriMesh s = gg::make_icosphere(1.0, 4);
  const gg::SilhouetteWindow w{-1.25, -1.25, 2.5, 500};
  const double frac = cv::countNonZero(gg::front_silhouette(s.V, s.F, w)) / (500.0 * 500.0);
  EXPECT_NEAR(frac, std::numbers::pi / (2.5 * 2.5), 0.01);
}

TEST(PlotSvg, HasOnePolylinePerSeries) {
  const std::string svg = gg::plot_series_svg({{"cd", {1.0, 0.5, 0.25}}, {"lap", {0.1, 0.2, 0.1}}}, "loss");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  std::size_t n = 0, pos = 0;
  while ((pos = svg.find("<polyline", pos)) != std::string::npos) ++n, ++pos;
  EXPECT_EQ(n, 2u);
  EXPECT_NE(svg.find(">cd<"), std::string::npos);
}

TEST(PlotSvg, LogRangeIgnoresTinyValuesAndTicksAreWholeIterations) {
  std::vector<double> v(151);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 10.0 / double(i + 1);
  v[100] = 1e-30;  // a term that reached (almost) zero
  const std::string svg = gg::plot_series_svg({{"cd", v}}, "loss");
  // Decades 1e-2 .. 1e1 (the values 10 / (i + 1)); the 1e-30 value is left out.
  EXPECT_NE(svg.find(">1e1<"), std::string::npos);
  EXPECT_NE(svg.find(">1e-2<"), std::string::npos);
  EXPECT_EQ(svg.find(">1e-3<"), std::string::npos);
  EXPECT_EQ(svg.find(">1e-30<"), std::string::npos);
  // 150 iterations: ticks every 50 (1-2-5 steps, at most 6 intervals).
  for (const char* t : {">0<", ">50<", ">100<", ">150<"}) EXPECT_NE(svg.find(t), std::string::npos) << t;
  EXPECT_EQ(svg.find(">38<"), std::string::npos);  // (n - 1) / 4 = 37.5 ticks are gone
}

#include "gg/eval/compare.h"

TEST(MultiviewIou, IdenticalIsOneAndDifferentIsLess) {
  const gg::TriMesh s = gg::make_icosphere(1.0, 2);
  EXPECT_NEAR(gg::multiview_silhouette_iou(s.V, s.F, s.V, s.F, 64), 1.0, 1e-12);
  gg::TriMesh t = s;
  t.V.col(0) *= 0.5;  // a flattened copy: same after normalisation only from the side
  const double iou = gg::multiview_silhouette_iou(s.V, s.F, t.V, t.F, 64);
  EXPECT_LT(iou, 0.9);
  EXPECT_GT(iou, 0.3);
}
