// Segmentation of garments that share the background's colour: white stripes reaching the
// outline, white-on-white prints, low contrast, cast shadows and a grey gradient background. Each
// picture is drawn with OpenCV; the drawn polygon is the truth the mask is measured against.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "gg/guide/segment.h"
#include "guide/test_segment_util.h"

namespace {

using gg::test::mask_iou;
using gg::test::photo_noise;
using gg::test::reference_mask;
using gg::test::tshirt_polygon;

constexpr int kW = 400, kH = 480;

cv::Mat shirt_mask() { return reference_mask(tshirt_polygon(kW, kH), {kW, kH}); }

// `fabric` painted inside the shirt polygon over `background` (anti-aliased outline).
cv::Mat compose(const cv::Mat& background, const cv::Mat& fabric) {
  cv::Mat alpha = cv::Mat::zeros(kH, kW, CV_8U);
  cv::fillPoly(alpha, std::vector<std::vector<cv::Point>>{tshirt_polygon(kW, kH)},
               cv::Scalar(255), cv::LINE_AA);
  cv::Mat out(kH, kW, CV_8UC3);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double a = alpha.at<unsigned char>(y, x) / 255.0;
      const cv::Vec3b b = background.at<cv::Vec3b>(y, x), f = fabric.at<cv::Vec3b>(y, x);
      cv::Vec3b& o = out.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) o[c] = cv::saturate_cast<unsigned char>(a * f[c] + (1 - a) * b[c]);
    }
  }
  return out;
}

cv::Mat plain(cv::Scalar colour) { return cv::Mat(kH, kW, CV_8UC3, colour); }

// Navy and pure white horizontal stripes: every white stripe meets the white background.
cv::Mat striped_fabric(int period, int navy) {
  cv::Mat f = plain({255, 255, 255});
  for (int y = 0; y < kH; y += period) {
    cv::rectangle(f, cv::Rect(0, y, kW, navy), cv::Scalar(90, 40, 25), cv::FILLED);
  }
  return f;
}

double segment_iou(const cv::Mat& bgr, gg::SegmentResult* out = nullptr) {
  gg::GarmentImage g;
  g.bgr = bgr;
  g.path = "hard.jpg";
  gg::SegmentResult r = gg::segment_garment(g);
  const double iou = mask_iou(r.mask, shirt_mask());
  std::printf("    method %s, confidence %.2f, IoU %.3f\n", r.method.c_str(), r.confidence, iou);
  if (out) *out = std::move(r);
  return iou;
}

TEST(SegmentHard, WhiteStripesOnWhite) {
  for (const auto& [period, navy] : {std::pair{24, 12}, std::pair{30, 10}, std::pair{16, 8}}) {
    gg::SegmentResult r;
    const double iou =
        segment_iou(photo_noise(compose(plain({255, 255, 255}), striped_fabric(period, navy)), 2.0, 85), &r);
    RecordProperty("iou_" + std::to_string(period), std::to_string(iou));
    EXPECT_GE(iou, 0.9) << "period " << period;
    EXPECT_GT(r.confidence, 0.0);
    EXPECT_LE(r.confidence, 1.0);
  }
}

TEST(SegmentHard, WhiteOnWhitePrint) {
  // An off-white shirt with a pure white print reaching the shirt's edge, on white.
  cv::Mat fabric = plain({228, 232, 232});
  cv::rectangle(fabric, cv::Rect(0, 150, kW, 40), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::circle(fabric, cv::Point(kW / 2, 300), 60, cv::Scalar(255, 255, 255), cv::FILLED);
  const double iou = segment_iou(photo_noise(compose(plain({255, 255, 255}), fabric), 2.0, 85));
  RecordProperty("iou", std::to_string(iou));
  EXPECT_GE(iou, 0.9);
}

TEST(SegmentHard, NearWhiteShirtWithColouredPrintOnWhite) {
  // An off-white shirt 10-14 shades under the background, with soft folds and a small, crisp
  // coloured print: the default keying threshold swallows the shirt and leaves only the print (a
  // crisp, compact remnant), so the keying must go closer to the background colour and prefer the
  // whole shirt to the remnant.
  for (int shade : {240, 236}) {
    cv::Mat fabric(kH, kW, CV_8UC3);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const int v = shade + static_cast<int>(std::lround(5.0 * std::sin(x / 17.0 + y / 61.0)));
        fabric.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<unsigned char>(v), cv::saturate_cast<unsigned char>(v),
                                               cv::saturate_cast<unsigned char>(v + 1));
      }
    }
    cv::putText(fabric, "GG", cv::Point(210, 160), cv::FONT_HERSHEY_DUPLEX, 1.2, cv::Scalar(30, 20, 210), 3,
                cv::LINE_AA);
    cv::circle(fabric, cv::Point(240, 200), 16, cv::Scalar(20, 200, 240), cv::FILLED, cv::LINE_AA);
    gg::SegmentResult r;
    const double iou = segment_iou(photo_noise(compose(plain({250, 250, 250}), fabric), 2.0, 85), &r);
    RecordProperty("iou_" + std::to_string(shade), std::to_string(iou));
    EXPECT_GE(iou, 0.93) << "shade " << shade << ", " << r.method;
    EXPECT_GT(r.key_threshold, 0.0);
  }
}

TEST(SegmentHard, LowContrast) {
  // Light grey shirt (Delta E about 9) on white.
  const double iou =
      segment_iou(photo_noise(compose(plain({255, 255, 255}), plain({228, 228, 228})), 2.0, 85));
  RecordProperty("iou", std::to_string(iou));
  EXPECT_GE(iou, 0.93);
}

TEST(SegmentHard, CastShadow) {
  // A soft shadow offset down-right of the garment darkens the white background.
  cv::Mat shadow = cv::Mat::zeros(kH, kW, CV_8U);
  std::vector<cv::Point> poly = tshirt_polygon(kW, kH);
  for (auto& p : poly) p += cv::Point(14, 18);
  cv::fillPoly(shadow, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  cv::GaussianBlur(shadow, shadow, cv::Size(0, 0), 8.0);
  cv::Mat bg = plain({250, 250, 250});
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double s = 1.0 - 0.35 * shadow.at<unsigned char>(y, x) / 255.0;
      cv::Vec3b& b = bg.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) b[c] = cv::saturate_cast<unsigned char>(b[c] * s);
    }
  }
  const double iou = segment_iou(photo_noise(compose(bg, plain({60, 140, 200})), 2.0, 85));
  RecordProperty("iou", std::to_string(iou));
  EXPECT_GE(iou, 0.93);
}

TEST(SegmentHard, GreyGradientBackground) {
  // Studio backdrop: light grey at the top to mid grey at the bottom; a grey shirt whose colour
  // equals the backdrop's somewhere in the middle.
  cv::Mat bg(kH, kW, CV_8UC3);
  for (int y = 0; y < kH; ++y) bg.row(y).setTo(cv::Scalar::all(225 - 90.0 * y / kH));
  const double iou = segment_iou(photo_noise(compose(bg, plain({150, 155, 160})), 2.0, 85));
  RecordProperty("iou", std::to_string(iou));
  EXPECT_GE(iou, 0.9);
}

TEST(SegmentHard, VignettedBackdrop) {
  // A lens's vignette: a light backdrop brightest in the middle and about 60 grey levels darker in
  // the corners, in the middle of the frame a darker-than-centre shirt whose colour the backdrop
  // takes part way out. An affine background fitted to the border sees the bright middle as
  // garment; the radial term of the model does not.
  cv::Mat bg(kH, kW, CV_8UC3);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double u = 2.0 * x / (kW - 1) - 1.0, v = 2.0 * y / (kH - 1) - 1.0;
      bg.at<cv::Vec3b>(y, x) = cv::Vec3b::all(cv::saturate_cast<unsigned char>(240 - 30.0 * (u * u + v * v)));
    }
  const double iou = segment_iou(photo_noise(compose(bg, plain({150, 120, 110})), 2.0, 85));
  RecordProperty("iou", std::to_string(iou));
  EXPECT_GE(iou, 0.98);  // 0.966 with an affine model alone
}

}  // namespace
