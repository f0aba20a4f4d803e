// Synthetic garment pictures for the segmentation tests: a T-shirt outline in image coordinates,
// drawn crisp as the reference and anti-aliased, noisy and JPEG-compressed as the "photo".
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace gg::test {

// A T-shirt silhouette (body, sleeves, neckline) inside a w x h picture with margins.
inline std::vector<cv::Point> tshirt_polygon(int w, int h) {
  const double n[][2] = {{0.38, 0.12}, {0.45, 0.17}, {0.55, 0.17}, {0.62, 0.12}, {0.84, 0.22},
                         {0.92, 0.42}, {0.78, 0.47}, {0.72, 0.38}, {0.72, 0.88}, {0.28, 0.88},
                         {0.28, 0.38}, {0.22, 0.47}, {0.08, 0.42}, {0.16, 0.22}};
  std::vector<cv::Point> p;
  for (const auto& q : n) p.emplace_back(int(q[0] * w), int(q[1] * h));
  return p;
}

inline cv::Mat reference_mask(const std::vector<cv::Point>& poly, cv::Size size) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255), cv::LINE_8);
  return m;
}

inline double mask_iou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero((a > 0) & (b > 0));
  const double uni = cv::countNonZero((a > 0) | (b > 0));
  return uni > 0 ? inter / uni : 1.0;
}

// Gaussian noise (fixed seed) then a JPEG round trip at the given quality.
inline cv::Mat photo_noise(const cv::Mat& bgr, double sigma, int quality, uint64_t seed = 7) {
  cv::Mat noise(bgr.size(), CV_16SC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(sigma));
  cv::Mat noisy;
  cv::Mat wide;
  bgr.convertTo(wide, CV_16SC3);
  wide += noise;
  wide.convertTo(noisy, CV_8UC3);
  std::vector<unsigned char> bytes;
  cv::imencode(".jpg", noisy, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  return cv::imdecode(bytes, cv::IMREAD_COLOR);
}

}  // namespace gg::test
