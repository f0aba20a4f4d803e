// The unseen back without a back photo: the front's fabric continues there, its print does not;
// and the outline's colour (background, shadow) never lands on the sides.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "texture/two_sheets.h"
#include "gg/mesh/primitives.h"
#include "gg/render/image_camera.h"
#include "gg/texture/estimate_texture.h"
#include "gg/texture/fabric_print.h"

namespace gg {
namespace {

const cv::Vec3b kFabric(170, 90, 40);  // BGR: a mid blue

int max_diff(const cv::Vec3b& a, const cv::Vec3b& b) {
  int d = 0;
  for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a[k]) - int(b[k])));
  return d;
}


// Plain fabric with a chest print: lettering and a red disc, on the wearer's left.
cv::Mat printed_shirt(cv::Mat* print_truth) {
  cv::Mat img(200, 200, CV_8UC3, cv::Scalar(kFabric[0], kFabric[1], kFabric[2]));
  *print_truth = cv::Mat::zeros(img.size(), CV_8U);
  cv::putText(img, "GG", cv::Point(42, 80), cv::FONT_HERSHEY_DUPLEX, 1.4, cv::Scalar(245, 245, 245), 4,
              cv::LINE_AA);
  cv::putText(*print_truth, "GG", cv::Point(42, 80), cv::FONT_HERSHEY_DUPLEX, 1.4, cv::Scalar(255), 4,
              cv::LINE_8);
  cv::circle(img, cv::Point(70, 105), 14, cv::Scalar(30, 30, 220), cv::FILLED, cv::LINE_AA);
  cv::circle(*print_truth, cv::Point(70, 105), 14, cv::Scalar(255), cv::FILLED);
  return img;
}

// The back texel of the point at world (x, y) and the front texel of the same point.
cv::Vec3b back_texel(const cv::Mat& tex, double x, double y) {
  const int n = tex.cols;
  return tex.at<cv::Vec3b>(std::clamp(int((0.5 - y / 2) * n), 0, n - 1),
                           int((0.51 + 0.49 * (x / 2 + 0.5)) * n));
}
cv::Vec3b front_texel(const cv::Mat& tex, double x, double y) {
  const int n = tex.cols;
  return tex.at<cv::Vec3b>(std::clamp(int((0.5 - y / 2) * n), 0, n - 1), int(0.49 * (x / 2 + 0.5) * n));
}

struct PrintStats {
  double back_off_fabric = 0.0;   // share of print-region back texels far from the fabric colour
  double front_off_fabric = 0.0;  // the same on the front (the print must stay there)
};

PrintStats print_stats(const cv::Mat& tex, const cv::Mat& print_truth) {
  int n = 0, back = 0, front = 0;
  for (int py = 0; py < 200; py += 2)
    for (int px = 0; px < 200; px += 2) {
      if (!print_truth.at<uchar>(py, px)) continue;
      const double x = (px - 100.0) / 100.0, y = (100.0 - py) / 100.0;
      ++n;
      back += max_diff(back_texel(tex, x, y), kFabric) > 40;
      front += max_diff(front_texel(tex, x, y), kFabric) > 40;
    }
  return {double(back) / n, double(front) / n};
}

TEST(BackFabric, ChestPrintIsNotMirroredOntoTheBack) {
  cv::Mat truth;
  const cv::Mat img = printed_shirt(&truth);
  const PixelFromXy A = make_pixel_from_xy(100.0, 100.0, 100.0);
  TextureOptions o;
  o.size = 256;
  o.view_selection = false;
  const TextureResult r = estimate_texture(two_sheets(16), img, cv::Mat(), A, {}, o);
  const PrintStats s = print_stats(r.texture, truth);
  RecordProperty("back_off_fabric", std::to_string(s.back_off_fabric));
  EXPECT_GT(s.front_off_fabric, 0.6) << "the front keeps its print";
  EXPECT_LT(s.back_off_fabric, 0.03) << "the back shows the print";
  EXPECT_EQ(r.report["views"][1]["source"], "mirrored front fabric (print removed)");
  EXPECT_GT(r.report["front_print_fraction"].get<double>(), 0.01);

  // The old heuristic copies the print: the measure above does see it.
  o.back_without_print = false;
  const TextureResult m = estimate_texture(two_sheets(16), img, cv::Mat(), A, {}, o);
  EXPECT_GT(print_stats(m.texture, truth).back_off_fabric, 0.5);
}

TEST(BackFabric, StripedFabricIsFabricNotPrint) {
  cv::Mat img(200, 200, CV_8UC3, cv::Scalar(kFabric[0], kFabric[1], kFabric[2]));
  for (int y = 0; y < 200; y += 20) img(cv::Rect(0, y, 200, 8)).setTo(cv::Scalar(245, 245, 245));
  const FabricPrint fp = separate_fabric_print(img, cv::Mat(img.size(), CV_8U, cv::Scalar(255)));
  EXPECT_EQ(fp.fabric_colours, 2);
  EXPECT_LT(fp.print_fraction, 0.01);
  EXPECT_EQ(cv::norm(fp.fabric, img, cv::NORM_INF), 0.0);
}

TEST(BackFabric, SidesTakeNoOutlineColour) {
  // A tube seen from the front, its silhouette exactly the mask; the picture's fabric ends 3 px
  // inside it, where a grey shadow rim begins (the fit of a deformed garment to its picture is never
  // exact). (The classical painter's side views come out somewhat darker than the fabric; that is
  // not outline colour and not measured here.)
  const TriMesh tube = make_tube(0.6, 1.6, 64, 12);
  const PixelFromXy A = make_pixel_from_xy(100.0, 100.0, 100.0);
  cv::Mat img(200, 200, CV_8UC3, cv::Scalar(255, 255, 255));
  img(cv::Rect(40, 20, 120, 160)).setTo(cv::Scalar(120, 120, 120));
  img(cv::Rect(43, 23, 114, 154)).setTo(cv::Scalar(kFabric[0], kFabric[1], kFabric[2]));
  cv::Mat mask = cv::Mat::zeros(img.size(), CV_8U);
  mask(cv::Rect(40, 20, 120, 160)).setTo(255);
  auto contaminated = [&](const TextureOptions& o) {
    const TextureResult r = estimate_texture(tube, img, mask, A, {}, o);
    int bad = 0, total = 0;
    for (int y = 0; y < o.size; ++y)
      for (int x = 0; x < o.size; ++x) {
        if (r.source.at<uchar>(y, x) < kTexelHarmonic) continue;
        ++total;
        // Outline colour: nearer the background or the shadow than the fabric.
        const cv::Vec3d c = r.texture.at<cv::Vec3b>(y, x);
        const double fabric = cv::norm(c - cv::Vec3d(kFabric)), white = cv::norm(c - cv::Vec3d(255, 255, 255)),
                     shadow = cv::norm(c - cv::Vec3d(120, 120, 120));
        bad += std::min(white, shadow) < fabric;
      }
    return double(bad) / std::max(1, total);
  };
  TextureOptions o;
  o.size = 256;
  const double now = contaminated(o);
  RecordProperty("contaminated", std::to_string(now));
  EXPECT_EQ(now, 0.0);
  o.edge_erosion = 0.0;
  o.input_grazing_cos = 0.0;
  o.cosine_power = 1.0;
  EXPECT_GT(contaminated(o), 0.0) << "the measure sees the smear without the erosion";
}

}  // namespace
}  // namespace gg
