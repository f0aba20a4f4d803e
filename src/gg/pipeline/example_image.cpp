#include "gg/pipeline/example_image.h"

#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"

namespace gg {
namespace {

// Outlines in unit coordinates (x right in [-0.5, 0.5], y down in [0, 1]), left half mirrored.
std::vector<cv::Point2d> half_outline(const std::string& kind) {
  if (kind == "tshirt") {
    return {{0.0, 0.10}, {-0.09, 0.08}, {-0.20, 0.11}, {-0.40, 0.24}, {-0.33, 0.36},
            {-0.25, 0.31}, {-0.25, 0.92}, {0.0, 0.93}};
  }
  if (kind == "longsleeve") {
    return {{0.0, 0.10}, {-0.09, 0.08}, {-0.20, 0.11}, {-0.35, 0.26}, {-0.45, 0.78}, {-0.37, 0.80},
            {-0.27, 0.38}, {-0.25, 0.92}, {0.0, 0.93}};
  }
  if (kind == "dress") {
    return {{0.0, 0.12}, {-0.08, 0.05}, {-0.13, 0.05}, {-0.18, 0.20}, {-0.16, 0.42},
            {-0.36, 0.95}, {0.0, 0.97}};
  }
  throw InvalidInputError("example image: unknown kind '" + kind + "' (tshirt, longsleeve, dress)");
}

}  // namespace

cv::Mat make_example_photo(const std::string& kind, int height) {
  const std::vector<cv::Point2d> half = half_outline(kind);
  const int width = int(std::lround(0.8 * height));
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(246, 246, 246));
  // The garment polygon: left half, then the mirrored right half in reverse.
  std::vector<cv::Point> poly;
  auto to_px = [&](cv::Point2d p) {
    return cv::Point(int(std::lround((0.5 + p.x) * width)), int(std::lround(p.y * height)));
  };
  for (const auto& p : half) poly.push_back(to_px(p));
  for (auto it = half.rbegin(); it != half.rend(); ++it) {
    if (it->x != 0.0) poly.push_back(to_px({-it->x, it->y}));
  }
  cv::Mat mask = cv::Mat::zeros(img.size(), CV_8U);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255), cv::LINE_AA);
  // Fabric: a stripe print and a soft horizontal shading toward the sides.
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double m = mask.at<unsigned char>(y, x) / 255.0;
      if (m <= 0.0) continue;
      const bool stripe = (y / std::max(1, height / 24)) % 2 == 0;
      const double shade = 0.8 + 0.2 * std::cos(3.0 * (double(x) / width - 0.5));
      const cv::Vec3d fabric = stripe ? cv::Vec3d(150, 60, 30) : cv::Vec3d(205, 170, 120);
      cv::Vec3b& px = img.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) px[c] = cv::saturate_cast<unsigned char>((1 - m) * px[c] + m * shade * fabric[c]);
    }
  }
  // A white print in the middle: same colour as the background, so it tests that keying keeps it.
  cv::circle(img, cv::Point(width / 2, int(0.45 * height)), height / 14, cv::Scalar(246, 246, 246), -1,
             cv::LINE_AA);
  return img;
}

}  // namespace gg
