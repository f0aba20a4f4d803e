#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/guide/segment.h"
#include "guide/test_segment_util.h"
#include "io/io_test_util.h"

namespace {

using gg::GarmentImage;
using gg::SegmentOptions;
using gg::segment_garment;
using gg::test::mask_iou;
using gg::test::photo_noise;
using gg::test::reference_mask;
using gg::test::tshirt_polygon;

GarmentImage picture(const cv::Mat& bgr, const std::string& name = "shirt.jpg") {
  GarmentImage g;
  g.bgr = bgr;
  g.path = name;
  return g;
}

// A T-shirt of `shirt` colour on `background`, anti-aliased, with noise and JPEG artefacts.
cv::Mat shirt_photo(cv::Size size, cv::Scalar background, cv::Scalar shirt, double sigma = 3.0) {
  cv::Mat img(size, CV_8UC3, background);
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{tshirt_polygon(size.width, size.height)},
               shirt, cv::LINE_AA);
  return photo_noise(img, sigma, 80);
}

std::string invalid_input_message(const GarmentImage& g, const SegmentOptions& o = {}) {
  try {
    segment_garment(g, o);
  } catch (const gg::InvalidInputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InvalidInputError";
  return {};
}

bool has_warning(const gg::SegmentResult& r, const std::string& text) {
  for (const auto& w : r.warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

void expect_binary(const cv::Mat& m, cv::Size size) {
  ASSERT_EQ(m.size(), size);
  ASSERT_EQ(m.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(m == 0) + cv::countNonZero(m == 255), int(m.total()));
}

TEST(Segment, KeyingOnWhiteMatchesTheShape) {
  const cv::Size size(640, 800);  // larger than the work side: exercises the upsampling
  const auto img = picture(shirt_photo(size, {255, 255, 255}, {40, 60, 200}));
  const auto r = segment_garment(img);
  expect_binary(r.mask, size);
  EXPECT_NE(r.method.find("keying"), std::string::npos) << r.method;
  EXPECT_TRUE(r.method.ends_with("+grabcut")) << r.method;
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  EXPECT_GT(r.confidence, 0.8);
  const double iou = mask_iou(r.mask, reference_mask(tshirt_polygon(640, 800), size));
  RecordProperty("iou", std::to_string(iou));
  EXPECT_GE(iou, 0.95) << iou;
}

TEST(Segment, IsDeterministic) {
  const auto img = picture(shirt_photo({300, 360}, {235, 240, 240}, {90, 160, 60}));
  const auto a = segment_garment(img);
  cv::theRNG().state = 12345;  // what ran before must not matter
  const auto b = segment_garment(img);
  EXPECT_TRUE(a.method.ends_with("keying+grabcut")) << a.method;
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(cv::countNonZero(a.mask ^ b.mask), 0);
}

TEST(Segment, KeyingOnGrayWithNoiseMatchesTheShape) {
  const cv::Size size(480, 400);
  const auto img = picture(shirt_photo(size, {128, 128, 128}, {180, 90, 30}, 6.0));
  const auto r = segment_garment(img);
  expect_binary(r.mask, size);
  const double iou = mask_iou(r.mask, reference_mask(tshirt_polygon(480, 400), size));
  RecordProperty("iou", std::to_string(iou));
  EXPECT_GE(iou, 0.95) << iou;

  SegmentOptions plain;
  plain.grabcut = false;
  const auto k = segment_garment(img, plain);
  EXPECT_TRUE(k.method.ends_with("keying")) << k.method;
  const double iou_k = mask_iou(k.mask, reference_mask(tshirt_polygon(480, 400), size));
  RecordProperty("iou_k", std::to_string(iou_k));
  EXPECT_GE(iou_k, 0.95) << iou_k;
}

TEST(Segment, BackgroundColouredRegionInsideTheGarmentStays) {
  const cv::Size size(400, 480);
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto poly = tshirt_polygon(size.width, size.height);
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(35, 30, 30),
               cv::LINE_AA);
  const cv::Rect logo(160, 200, 80, 70);  // white, the background's colour
  cv::rectangle(img, logo, cv::Scalar(255, 255, 255), cv::FILLED);
  const auto r = segment_garment(picture(photo_noise(img, 2.0, 85)));
  EXPECT_EQ(cv::countNonZero(r.mask(logo)), logo.area());
  const double iou = mask_iou(r.mask, reference_mask(poly, size));
  RecordProperty("iou", std::to_string(iou));
  EXPECT_GE(iou, 0.95) << iou;
}

TEST(Segment, AlphaChannelIsUsedEvenWhenColoursMatch) {
  const cv::Size size(300, 360);
  GarmentImage g;
  g.bgr = cv::Mat(size, CV_8UC3, cv::Scalar(250, 250, 250));  // white shirt on white
  g.alpha = cv::Mat::zeros(size, CV_8U);
  const auto poly = tshirt_polygon(size.width, size.height);
  cv::fillPoly(g.alpha, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  g.alpha(cv::Rect(140, 200, 20, 20)).setTo(0);         // a hole: filled
  g.alpha(cv::Rect(5, 5, 10, 10)).setTo(255);           // a speck: dropped
  g.alpha(cv::Rect(20, 300, 30, 30)).setTo(100);        // semi-transparent: outside
  g.path = "shirt.png";
  const auto r = segment_garment(g);
  EXPECT_EQ(r.method, "alpha");
  EXPECT_EQ(cv::countNonZero(r.mask ^ reference_mask(poly, size)), 0);
}

TEST(Segment, RgbaPngFromDiskUsesAlpha) {
  gg::test::TempDir dir;
  const cv::Size size(200, 240);
  cv::Mat img(size, CV_8UC4, cv::Scalar(255, 255, 255, 0));
  const auto poly = tshirt_polygon(size.width, size.height);
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255, 255, 255, 255));
  cv::imwrite((dir / "s.png").string(), img);
  const auto r = segment_garment(gg::load_garment_image(dir / "s.png"));
  EXPECT_EQ(r.method, "alpha");
  EXPECT_EQ(cv::countNonZero(r.mask ^ reference_mask(poly, size)), 0);
}

cv::Mat sketch(cv::Size size, bool gap) {
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  auto poly = tshirt_polygon(size.width, size.height);
  for (size_t i = 0; i < poly.size(); ++i) {
    cv::Point a = poly[i], b = poly[(i + 1) % poly.size()];
    if (gap && i == 8) {  // the hem, broken in the middle by a 10 px gap
      const cv::Point mid = (a + b) / 2;
      cv::line(img, a, mid + cv::Point(5, 0), cv::Scalar(20, 20, 20), 3, cv::LINE_AA);
      cv::line(img, mid - cv::Point(5, 0), b, cv::Scalar(20, 20, 20), 3, cv::LINE_AA);
      continue;
    }
    cv::line(img, a, b, cv::Scalar(20, 20, 20), 3, cv::LINE_AA);
  }
  // Inner detail strokes (a pocket, a seam) must not split the garment.
  cv::rectangle(img, cv::Rect(size.width * 55 / 100, size.height * 45 / 100, 40, 40),
                cv::Scalar(40, 40, 40), 2);
  cv::line(img, cv::Point(size.width / 2, size.height / 4), cv::Point(size.width / 2, size.height * 3 / 4),
           cv::Scalar(60, 60, 60), 1);
  return photo_noise(img, 2.0, 85);
}

TEST(Segment, SketchOutlineIsFilled) {
  const cv::Size size(640, 720);
  for (bool gap : {false, true}) {
    SegmentOptions o;
    o.sketch = true;
    const auto r = segment_garment(picture(sketch(size, gap), "sketch.png"), o);
    EXPECT_EQ(r.method, "sketch");
    expect_binary(r.mask, size);
    const double iou = mask_iou(r.mask, reference_mask(tshirt_polygon(640, 720), size));
    RecordProperty("iou", std::to_string(iou));
    EXPECT_GE(iou, 0.9) << "gap " << gap << ": " << iou;
  }
}

TEST(Segment, BlankImageHasNoGarment) {
  const auto img = picture(photo_noise(cv::Mat(200, 200, CV_8UC3, cv::Scalar::all(255)), 2, 80));
  const auto msg = invalid_input_message(img);
  EXPECT_EQ(msg.rfind("shirt.jpg: no garment found (", 0), 0u) << msg;
  SegmentOptions o;
  o.sketch = true;
  EXPECT_NE(invalid_input_message(img, o).find("no garment found"), std::string::npos);
}

TEST(Segment, TinySpeckIsNotAGarment) {
  cv::Mat img(300, 300, CV_8UC3, cv::Scalar::all(255));
  cv::circle(img, cv::Point(150, 150), 6, cv::Scalar(0, 0, 200), cv::FILLED);  // ~0.13%
  const auto msg = invalid_input_message(picture(img));
  EXPECT_NE(msg.find("no garment found (the mask covers only"), std::string::npos) << msg;
}

TEST(Segment, GarmentTouchingEveryBorderIsRefused) {
  cv::Mat img(300, 300, CV_8UC3, cv::Scalar::all(255));
  cv::rectangle(img, cv::Rect(110, 0, 80, 300), cv::Scalar(0, 0, 200), cv::FILLED);
  cv::rectangle(img, cv::Rect(0, 100, 300, 90), cv::Scalar(0, 0, 200), cv::FILLED);
  const auto msg = invalid_input_message(picture(img));
  EXPECT_EQ(msg.rfind("shirt.jpg: the garment touches every image border;", 0), 0u) << msg;
}

TEST(Segment, GarmentTouchingOneBorderWarns) {
  cv::Mat img(300, 300, CV_8UC3, cv::Scalar::all(255));
  cv::rectangle(img, cv::Rect(100, 80, 100, 220), cv::Scalar(0, 120, 0), cv::FILLED);
  const auto r = segment_garment(picture(img));
  EXPECT_TRUE(has_warning(r, "garment touches 1 image border")) << r.warnings.size();
  EXPECT_GE(mask_iou(r.mask, [] {
              cv::Mat m = cv::Mat::zeros(300, 300, CV_8U);
              m(cv::Rect(100, 80, 100, 220)).setTo(255);
              return m;
            }()),
            0.97);
}

TEST(Segment, CountTouchedBorders) {
  cv::Mat m = cv::Mat::zeros(20, 30, CV_8U);
  EXPECT_EQ(gg::count_touched_borders(m), 0);
  m.at<unsigned char>(0, 29) = 255;  // top-right corner: top and right
  EXPECT_EQ(gg::count_touched_borders(m), 2);
  m.at<unsigned char>(19, 5) = 255;
  EXPECT_EQ(gg::count_touched_borders(m), 3);
}

TEST(ReadMask, SameSizeResizedAndRefused) {
  gg::test::TempDir dir;
  cv::Mat m = cv::Mat::zeros(100, 80, CV_8U);
  m(cv::Rect(20, 30, 40, 50)).setTo(200);
  m(cv::Rect(0, 0, 10, 10)).setTo(100);  // below the threshold
  cv::imwrite((dir / "m.png").string(), m);
  const cv::Mat same = gg::read_mask(dir / "m.png", {80, 100});
  EXPECT_EQ(same.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(same), 40 * 50);
  EXPECT_EQ(same.at<unsigned char>(40, 30), 255);

  const cv::Mat big = gg::read_mask(dir / "m.png", {160, 200});
  EXPECT_EQ(big.size(), cv::Size(160, 200));
  EXPECT_EQ(cv::countNonZero(big), 4 * 40 * 50);

  try {
    gg::read_mask(dir / "m.png", {100, 100});
    ADD_FAILURE() << "no error";
  } catch (const gg::InvalidInputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir / "m.png").string(), 0), 0u) << e.what();
  }
  EXPECT_THROW(gg::read_mask(dir / "none.png", {80, 100}), gg::IoError);
}

TEST(ReadMask, ColourUsesFirstChannelAndAlphaWins) {
  gg::test::TempDir dir;
  cv::Mat c(60, 60, CV_8UC3, cv::Scalar(255, 255, 0));  // cyan: red (first channel) is 0
  c(cv::Rect(10, 10, 20, 20)).setTo(cv::Scalar(0, 0, 255));
  cv::imwrite((dir / "c.png").string(), c);
  EXPECT_EQ(cv::countNonZero(gg::read_mask(dir / "c.png", {60, 60})), 400);

  cv::Mat a(60, 60, CV_8UC4, cv::Scalar(255, 255, 255, 0));
  a(cv::Rect(5, 5, 30, 10)).setTo(cv::Scalar(0, 0, 0, 255));
  cv::imwrite((dir / "a.png").string(), a);
  EXPECT_EQ(cv::countNonZero(gg::read_mask(dir / "a.png", {60, 60})), 300);
}

}  // namespace
